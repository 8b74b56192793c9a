#include "grindforce/core/impedance_controller.hpp"

#include <algorithm>
#include <cmath>

namespace grindforce {
namespace {

constexpr bool finite(double x) noexcept { return std::isfinite(x); }

// clamp to +-limit; an infinite limit leaves the value as it is
inline double bound(double x, double limit) noexcept { return std::clamp(x, -limit, limit); }

}  // namespace

void ImpedanceController::configure(const ImpedanceParams& params) {
  // validate first, so a bad parameter set leaves the controller as it was
  params.validate();
  if (params.use_ntd) {
    TrackingDifferentiator ntd;
    ntd.configure(TrackingDifferentiatorParams{params.r, params.h, params.ts});
    ntd_ = ntd;
  }
  params_ = params;
  // gains implied by the law
  gains_ = law_gains(params);
  // reciprocals, so the step multiplies instead of dividing
  inv_ts_ = 1.0 / params.ts;
  inv_m_ = 1.0 / params.m;
  sigma_over_b_ = gains_.sigma / params.b;
  configured_ = true;
  reset();
}

void ImpedanceController::reset(double f_initial) noexcept {
  state_ = ImpedanceState{};
  state_.f_reference = f_initial;
  if (params_.use_ntd) ntd_.reset(f_initial);
}

Status ImpedanceController::step(double f_desired, double f_measured) noexcept {
  const ImpedanceParams& p = params_;
  ImpedanceState& s = state_;
  // refuse to run unconfigured, and refuse bad samples before any state changes
  if (!configured_) return s.last_status = Status::not_configured;
  if (!finite(f_desired) || !finite(f_measured)) return s.last_status = Status::non_finite_input;
  if (std::abs(f_desired) > p.force_limit || std::abs(f_measured) > p.force_limit)
    return s.last_status = Status::input_out_of_range;

  // the contact transition: free space until the measured force first exceeds the threshold
  const bool in_contact = s.phase != ContactPhase::free_space || f_measured > p.contact_threshold;
  const ContactPhase phase = s.phase != ContactPhase::free_space ? ContactPhase::force_control
                             : in_contact                        ? ContactPhase::contact
                                                                 : ContactPhase::free_space;
  const bool guarded = p.approach_speed > 0.0;

  // reference force: the NTD's output (restarted from the measured force at the end of a guarded
  // approach, held during it), or the desired force itself
  TrackingDifferentiator ntd = ntd_;
  double f_ref = f_desired;
  if (p.use_ntd) {
    if (guarded && phase == ContactPhase::contact) ntd.reset(f_measured);
    if (!guarded || in_contact) ntd.update(f_desired);
    f_ref = ntd.reference();
  }

  // force error and its difference quotient (no derivative kick on the first sample)
  const double eps = f_ref - f_measured;
  const double eps_rate = s.samples == 0 ? 0.0 : (eps - s.error) * inv_ts_;

  // damping update from the previous sample's PID of the error, then the integral; gated, the
  // adaptation runs from the contact sample, which is its first (no derivative from it)
  const LawGains& g = gains_;
  const bool gate = p.adapt_from_contact;
  const bool adapting = !gate || in_contact;
  const bool adapted_before = !gate || s.phase != ContactPhase::free_space;
  const double rate_prev = gate && s.phase == ContactPhase::contact ? 0.0 : s.error_rate;
  const double pid_prev = adapted_before ? g.kp * s.error + g.kd * rate_prev + g.ki * s.integral : 0.0;
  const double gamma = adapting ? bound(s.gamma - sigma_over_b_ * pid_prev, p.gamma_limit) : 0.0;
  const double integral = adapting ? bound(s.integral + p.ts * eps, p.integral_limit) : 0.0;

  // the adaptation term: b*Gamma (product form) or the paper's literal lambda form in project signs
  const double adapt = p.adaptation == DampingAdaptation::product ? p.b * gamma
                                                                  : p.b * gamma * s.dx_rate / (s.dx_rate - p.lambda);

  // impedance dynamics, integrated semi-implicitly as the spec writes them, on the impedance's own
  // displacement (the command offset without the feed-forward)
  // (a guarded approach instead moves at its speed until contact)
  const double u = g.kp * eps + g.kd * eps_rate;
  const double own = s.dx - s.feedforward;
  const bool approaching = guarded && !in_contact;
  const double accel = approaching ? 0.0 : (u - p.b * s.dx_rate - adapt - p.k * own) * inv_m_;
  const double rate = approaching ? p.approach_speed : s.dx_rate + p.ts * accel;
  const double moved = own + p.ts * rate;

  // the feed-forward displacement the reference force needs on the estimated contact (admittance)
  const double feedforward = g.feedforward * f_ref;
  const double dx = g.feedforward == 0.0 ? moved : moved + feedforward;
  const double delta_b = p.b * gamma / (std::abs(s.dx_rate) + p.lambda);

  // commit only a finite result; otherwise hold the last valid command
  // (non-short-circuit &, so the seven checks compile to one branch)
  if (!(finite(dx) & finite(rate) & finite(accel) & finite(gamma) & finite(integral) & finite(eps_rate) &
        finite(delta_b)))
    return s.last_status = Status::non_finite_state;
  if (std::abs(dx) > p.displacement_limit) return s.last_status = Status::output_out_of_range;
  ntd_ = ntd;
  s.dx = dx;
  s.feedforward = feedforward;
  s.dx_rate = rate;
  s.dx_accel = accel;
  s.gamma = gamma;
  s.integral = integral;
  s.error = eps;
  s.error_rate = eps_rate;
  s.f_reference = f_ref;
  s.delta_b = delta_b;
  if (phase == ContactPhase::contact) s.contact_sample = s.samples;
  s.phase = phase;
  ++s.samples;
  return s.last_status = Status::ok;
}

}  // namespace grindforce

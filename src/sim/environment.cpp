#include "grindforce/sim/environment.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "grindforce/core/validation.hpp"

namespace grindforce::sim {

namespace v = grindforce::validation;

void SurfaceParams::validate(std::string_view prefix) const { v::require_fields(prefix, *this, kSurfaceParameters); }

double SurfaceParams::position(double s) const noexcept {
  switch (profile) {
    case SurfaceProfile::flat: return 0.0;
    case SurfaceProfile::slope: return s * std::tan(angle_deg * std::numbers::pi / 180.0);
    case SurfaceProfile::arc: {
      // height of the arc above its start; beyond the arc's ends the surface stays at the end height
      const double u = std::min(std::abs(s - center), radius);
      const double height = std::sqrt(radius * radius - u * u) -
                            std::sqrt(std::max(0.0, radius * radius - center * center));
      return convex ? -height : height;
    }
    case SurfaceProfile::sinusoid: return amplitude * std::sin(2.0 * std::numbers::pi * s / wavelength);
  }
  return 0.0;
}

void EnvironmentParams::validate(std::string_view prefix) const {
  const std::string p = std::string(prefix) + ".";
  // the contact, then each part's schema
  v::require_fields(prefix, *this, kEnvironmentParameters);
  surface.validate(p + "surface");
  const std::string d = p + "disturbance";
  v::require_fields(d, disturbance, kDisturbanceParameters);
  v::require_fields(p + "patch", patch, kPatchParameters);
  thin_wall.validate(p + "thin_wall");
  // the disturbed stiffness must stay within the physical range
  const double room = std::min(stiffness - ranges::kStiffness.lo, ranges::kStiffness.hi - stiffness);
  const ranges::Allowed step = ranges::closed(ranges::kStiffness.lo - stiffness, ranges::kStiffness.hi - stiffness);
  const ranges::Allowed swing = ranges::closed(-room, room);
  if (disturbance.kind == DisturbanceKind::step)
    v::require_allowed(d + ".delta", disturbance.delta, step, step.lo, step.hi, "N/m");
  if (disturbance.kind == DisturbanceKind::sinusoid)
    v::require_allowed(d + ".amplitude", disturbance.amplitude, swing, swing.lo, swing.hi, "N/m");
}

double EnvironmentParams::stiffness_at(double t) const noexcept {
  if (disturbance.kind == DisturbanceKind::none || t < disturbance.start) return stiffness;
  if (disturbance.kind == DisturbanceKind::step) return stiffness + disturbance.delta;
  return stiffness +
         disturbance.amplitude * std::sin(2.0 * std::numbers::pi * disturbance.frequency_hz * (t - disturbance.start));
}

double EnvironmentParams::stiffness_at(double t, double s) const noexcept {
  const double k = stiffness_at(t);
  return patch.enabled ? k + (patch.stiffness - stiffness) * patch.weight(s) : k;
}

double EnvironmentParams::disturbance_onset() const noexcept {
  double onset = std::numeric_limits<double>::infinity();
  // over time: a step or a sinusoid that changes something
  const bool over_time = (disturbance.kind == DisturbanceKind::step && disturbance.delta != 0.0) ||
                         (disturbance.kind == DisturbanceKind::sinusoid && disturbance.amplitude != 0.0);
  if (over_time) onset = disturbance.start;
  // at a place: where its first blend (or its sharp edge) begins, reached at the feed speed
  if (patch.enabled && patch.stiffness != stiffness) {
    const double s0 = patch.start - 0.5 * std::max(patch.edge, 0.0);
    const double v = surface.feed_speed;
    const double at = s0 <= 0.0 ? 0.0 : (v > 0.0 ? s0 / v : std::numeric_limits<double>::infinity());
    onset = std::min(onset, at);
  }
  return onset;
}

double StiffnessPatch::weight(double s) const noexcept {
  // a sharp patch: in or out
  if (edge <= 0.0) return s >= start && s < start + length ? 1.0 : 0.0;
  // a smoothstep rising over [start - edge/2, start + edge/2], falling over the same at the far end
  const auto ramp = [this](double x) {
    const double u = std::clamp(x / edge + 0.5, 0.0, 1.0);
    return u * u * (3.0 - 2.0 * u);
  };
  return ramp(s - start) * ramp(start + length - s);
}

void Environment::configure(const EnvironmentParams& params, double ts) {
  params.validate();
  v::require_greater("sample_time", ts, 0.0);
  params_ = params;
  ts_ = ts;
  wall_.configure(params.thin_wall);
  reset(0.0);
}

void Environment::reset(double x0) noexcept {
  penetration_prev_ = std::max(0.0, x0 - surface_position(0.0));
  wall_.reset();
}

double Environment::surface_position(double t) const noexcept {
  return params_.surface.position(params_.surface.feed_speed * t);
}

double Environment::contact_force(double x, double t) noexcept {
  // unilateral contact: no force while the tool is off the surface
  const double penetration = x - surface_position(t);
  const double rate = (std::max(0.0, penetration) - penetration_prev_) / ts_;
  penetration_prev_ = std::max(0.0, penetration);
  const double ke = params_.stiffness_at(t, params_.surface.feed_speed * t);
  // a thin wall: the force at the mode's state now, then the mode moves on over the sample
  if (params_.thin_wall.enabled) {
    const double f = wall_.contact_force(ke, params_.damping, penetration, rate);
    wall_.advance(ke, params_.damping, penetration, rate, ts_);
    return f;
  }
  if (penetration <= 0.0) return 0.0;
  // spring-damper that can push but never pull
  return std::max(0.0, ke * penetration + params_.damping * rate);
}

}  // namespace grindforce::sim

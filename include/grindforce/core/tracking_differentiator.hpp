#pragma once
//! \file tracking_differentiator.hpp
//! \brief Han's nonlinear tracking differentiator (NTD, paper Eq. 1-4).
//!
//! Smooths a step in the desired force into a time-optimal, overshoot-free reference f_r with its
//! derivative. The discrete form is exactly the spec's (docs/control-law.md):
//! `fh = fhan(x1 - v0, x2, r, h); x1 += ts*x2; x2 += ts*fh`, with the reference x1 after the update.

#include <cmath>

#include "grindforce/core/status.hpp"

namespace grindforce {

//! Parameters of the tracking differentiator. Immutable once configured.
struct TrackingDifferentiatorParams {
  double r{100.0};   //!< acceleration bound of the reference [N/s^2]; > 0
  double h{0.01};    //!< filter factor [s]; >= ts (slightly larger than ts in practice)
  double ts{0.001};  //!< sample time [s]; > 0

  //! Throws std::invalid_argument naming the field, the value and the allowed range.
  void validate() const;
};

//! The NTD's own helper functions, out of the top namespace.
namespace ntd {
//! sign(x) with sign(0) = 0, as Han's fhan uses it (branch-free).
constexpr double sign(double x) noexcept {
  return static_cast<double>(static_cast<int>(x > 0.0) - static_cast<int>(x < 0.0));
}

//! fsg(x, d) = (sign(x + d) - sign(x - d)) / 2: 1 strictly inside |x| < d, 1/2 on the edge, else 0.
constexpr double fsg(double x, double d) noexcept { return 0.5 * (sign(x + d) - sign(x - d)); }
}  // namespace ntd

namespace detail {
//! fhan with d = r*h^2 precomputed; the per-sample form.
inline double fhan(double x1, double x2, double r, double h, double d) noexcept {
  using ntd::fsg;
  using ntd::sign;
  // the predicted error one step ahead
  const double a0 = h * x2;
  const double y = x1 + a0;
  // the switching curve: linear inside |y| < d (no square root needed there), parabolic outside;
  // the branches give bit for bit the blended formula a = (a0 + y) fsg + a2 (1 - fsg)
  const double fy = fsg(y, d);
  double a = a0 + y;
  if (fy != 1.0) {
    const double a1 = std::sqrt(d * (d + 8.0 * std::abs(y)));
    const double a2 = a0 + sign(y) * (a1 - d) * 0.5;
    a = a * fy + a2 * (1.0 - fy);
  }
  // linear feedback inside the layer |a| < d, bang-bang outside it
  const double fa = fsg(a, d);
  return -r * (a / d) * fa - r * sign(a) * (1.0 - fa);
}
}  // namespace detail

//! Han's time-optimal synthesis function fhan(x1, x2, r, h); |fhan| <= r always.
//! \param x1 tracking error (state minus input) [N]
//! \param x2 derivative state [N/s]
//! \param r acceleration bound [N/s^2]
//! \param h filter factor [s]
inline double fhan(double x1, double x2, double r, double h) noexcept {
  const double d = r * h * h;
  return detail::fhan(x1, x2, r, h, d);
}

//! State of the tracking differentiator: the reference and its derivative.
struct TrackingDifferentiatorState {
  double x1{0.0};  //!< reference f_r [N]
  double x2{0.0};  //!< derivative of the reference [N/s]
  double fh{0.0};  //!< last output of fhan, the reference's acceleration [N/s^2]
};

//! The NTD as a small value type: configure once, then update() once per sample.
class TrackingDifferentiator {
 public:
  //! Validates and stores the parameters, and resets the state to rest at 0. Throws on bad params.
  void configure(const TrackingDifferentiatorParams& params);
  //! Restarts at rest at `x1` (the force at start; 0 before contact).
  void reset(double x1 = 0.0) noexcept { state_ = TrackingDifferentiatorState{x1, 0.0, 0.0}; }
  //! Advances one sample towards input `v0`. A non-finite `v0` leaves the state unchanged and
  //! returns Status::non_finite_input. Real-time safe: no allocation, no exceptions.
  Status update(double v0) noexcept {
    // reject a non-finite input before touching the state
    if (!std::isfinite(v0)) return Status::non_finite_input;
    // the spec's order: fh from the old state, x1 from the old x2, then x2
    const double fh = detail::fhan(state_.x1 - v0, state_.x2, params_.r, params_.h, d_);
    state_.x1 += params_.ts * state_.x2;
    state_.x2 += params_.ts * fh;
    state_.fh = fh;
    return Status::ok;
  }

  //! The current reference f_r [N].
  double reference() const noexcept { return state_.x1; }
  //! The current derivative of the reference [N/s].
  double reference_rate() const noexcept { return state_.x2; }
  //! The full state.
  const TrackingDifferentiatorState& state() const noexcept { return state_; }
  //! The configured parameters.
  const TrackingDifferentiatorParams& params() const noexcept { return params_; }

 private:
  TrackingDifferentiatorParams params_{};
  TrackingDifferentiatorState state_{};
  double d_{1e-2};  // r*h^2, the boundary layer [N]
};

}  // namespace grindforce

#include "grindforce/core/tracking_differentiator.hpp"

#include <cmath>

#include "grindforce/core/validation.hpp"

namespace grindforce {

void TrackingDifferentiatorParams::validate() const {
  validation::require_greater("TrackingDifferentiatorParams.r", r, 0.0);
  validation::require_greater("TrackingDifferentiatorParams.ts", ts, 0.0);
  validation::require_at_least("TrackingDifferentiatorParams.h", h, ts);
}

double fhan(double x1, double x2, double r, double h) noexcept {
  // the boundary layer width and the predicted error one step ahead
  const double d = r * h * h;
  const double a0 = h * x2;
  const double y = x1 + a0;
  // switching curve: linear inside the layer |y| < d, parabolic outside
  const double a1 = std::sqrt(d * (d + 8.0 * std::abs(y)));
  const double a2 = a0 + sign(y) * (a1 - d) / 2.0;
  const double fy = fsg(y, d);
  const double a = (a0 + y) * fy + a2 * (1.0 - fy);
  // bang-bang outside the layer, linear feedback inside it
  const double fa = fsg(a, d);
  return -r * (a / d) * fa - r * sign(a) * (1.0 - fa);
}

void TrackingDifferentiator::configure(const TrackingDifferentiatorParams& params) {
  params.validate();
  params_ = params;
  reset();
}

Status TrackingDifferentiator::update(double v0) noexcept {
  // reject a non-finite input before touching the state
  if (!std::isfinite(v0)) return Status::non_finite_input;
  // the spec's order: fh from the old state, x1 from the old x2, then x2
  const double fh = fhan(state_.x1 - v0, state_.x2, params_.r, params_.h);
  state_.x1 += params_.ts * state_.x2;
  state_.x2 += params_.ts * fh;
  state_.fh = fh;
  return Status::ok;
}

}  // namespace grindforce

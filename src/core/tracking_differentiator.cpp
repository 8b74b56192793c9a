#include "grindforce/core/tracking_differentiator.hpp"

#include "grindforce/core/validation.hpp"

namespace grindforce {

void TrackingDifferentiatorParams::validate() const {
  validation::require_greater("TrackingDifferentiatorParams.r", r, 0.0);
  validation::require_greater("TrackingDifferentiatorParams.ts", ts, 0.0);
  validation::require_at_least("TrackingDifferentiatorParams.h", h, ts);
}

void TrackingDifferentiator::configure(const TrackingDifferentiatorParams& params) {
  params.validate();
  params_ = params;
  d_ = params.r * params.h * params.h;
  reset();
}

}  // namespace grindforce

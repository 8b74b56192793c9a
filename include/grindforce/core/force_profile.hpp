#pragma once
//! \file force_profile.hpp
//! \brief The desired force over time, as a scenario or a runtime config gives it.

#include <limits>

namespace grindforce {

//! The desired force over time: `desired` from t = 0, then optionally `step_value` from `step_time`.
struct ForceProfile {
  double desired{5.0};                                        //!< desired force from t = 0 [N], pressing-positive
  double step_time{std::numeric_limits<double>::infinity()};  //!< time of a second step [s]; inf = none
  double step_value{0.0};                                     //!< desired force after step_time [N]

  //! The desired force at time t [N].
  double at(double t) const noexcept { return t < step_time ? desired : step_value; }
};

}  // namespace grindforce

#include "grindforce/runtime/runtime_params.hpp"

#include <limits>
#include <string>

#include "grindforce/core/validation.hpp"

namespace grindforce::runtime {

void RuntimeParams::validate(std::string_view prefix) const {
  const std::string p = std::string(prefix) + ".";
  namespace v = validation;
  // the law, then the force it is asked for and where the tool starts
  law.validate(p + "law");
  v::require_finite(p + "force.desired", force.desired);
  if (force.step_time != std::numeric_limits<double>::infinity())
    v::require_greater(p + "force.step_time", force.step_time, 0.0);
  v::require_finite(p + "force.step_value", force.step_value);
  v::require_closed_interval(p + "x_start", x_start, -1.0, 1.0);
}

}  // namespace grindforce::runtime

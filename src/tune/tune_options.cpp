#include "grindforce/tune/tune_options.hpp"

#include <fmt/format.h>

#include <stdexcept>

#include "grindforce/core/validation.hpp"

namespace grindforce::tune {

using validation::require_closed_interval;
using validation::require_greater;

void CostWeights::validate(std::string_view prefix) const {
  const auto field = [&](std::string_view name) { return fmt::format("{}.{}", prefix, name); };
  // each weight is a finite non-negative number, and one of them counts
  require_closed_interval(field("overshoot"), overshoot, 0.0, 1e6);
  require_closed_interval(field("band"), band, 0.0, 1e6);
  require_closed_interval(field("settling"), settling, 0.0, 1e6);
  require_closed_interval(field("rms"), rms, 0.0, 1e6);
  require_closed_interval(field("ise"), ise, 0.0, 1e6);
  if (overshoot + band + settling + rms + ise <= 0.0)
    throw std::invalid_argument(fmt::format("{}: every weight is 0, so every candidate would cost the same", prefix));
}

void TuneOptions::validate() const {
  // each searched parameter once: a second would write its key twice into tuned.yaml
  for (std::size_t i = 0; i < parameters.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (parameters[i] == parameters[j])
        throw std::invalid_argument(
            fmt::format("parameters: '{}' is given twice (entries {} and {}); name each parameter once", parameters[i],
                        j + 1, i + 1));
  // the robust ranges
  require_greater("stiffness_lo_factor", stiffness_lo_factor, 0.0);
  if (stiffness_lo_factor > 1.0)
    throw std::invalid_argument(fmt::format(
        "stiffness_lo_factor = {} is out of range: must satisfy 0 < stiffness_lo_factor <= 1", stiffness_lo_factor));
  require_closed_interval("stiffness_hi_factor", stiffness_hi_factor, 1.0, 1e3);
  if (delay_lo < -1 || delay_lo > 64)
    throw std::invalid_argument(
        fmt::format("delay_lo = {} is out of range: must be -1 (the default) or 0..64", delay_lo));
  if (delay_hi < -1 || delay_hi > 64)
    throw std::invalid_argument(
        fmt::format("delay_hi = {} is out of range: must be -1 (the default) or 0..64", delay_hi));
  if (delay_lo >= 0 && delay_hi >= 0 && delay_lo > delay_hi)
    throw std::invalid_argument(
        fmt::format("delay range {}:{} is empty: the low end must not exceed the high end", delay_lo, delay_hi));
  require_closed_interval("stability_margin", stability_margin, 0.0, 0.5);
  require_closed_interval("displacement_limit", displacement_limit, 0.0, 1.0);
  require_closed_interval("displacement_rate_limit", displacement_rate_limit, 0.0, 100.0);
  if (stiffness_points < 2 || stiffness_points > 101)
    throw std::invalid_argument(fmt::format("stiffness_points = {} is out of range: must be 2..101", stiffness_points));
  // the cost and the budget
  weights.validate();
  if (evaluations != 0 && (evaluations < 10 || evaluations > 10'000'000))
    throw std::invalid_argument(
        fmt::format("evaluations = {} is out of range: must be 0 (the plant's default) or 10..10^7", evaluations));
  require_closed_interval("budget_s", budget_s, 0.0, 1e6);
  if (jobs < 0 || jobs > 256)
    throw std::invalid_argument(fmt::format("jobs = {} is out of range: must be 0 (every core) or 1..256", jobs));
}

}  // namespace grindforce::tune

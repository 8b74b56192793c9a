#pragma once
//! \file timing.hpp
//! \brief Percentiles of the loop's measured durations (periods, latencies).

#include <cstdint>
#include <vector>

namespace grindforce::runtime {

//! Percentiles of a set of durations [ns].
struct TimingSummary {
  std::int64_t p50{0};     //!< median
  std::int64_t p99{0};     //!< 99th percentile
  std::int64_t p999{0};    //!< 99.9th percentile
  std::int64_t max{0};     //!< largest
  std::uint64_t count{0};  //!< how many
};

//! Sorts `values` and summarises them (nearest-rank percentiles).
TimingSummary summarise(std::vector<std::int64_t>& values);

}  // namespace grindforce::runtime

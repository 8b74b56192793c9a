#pragma once
//! \file timing.hpp
//! \brief Percentiles of the loop's measured durations (periods, latencies), in bounded memory.

#include <array>
#include <cstdint>

namespace grindforce::runtime {

//! Percentiles of a set of durations [ns].
struct TimingSummary {
  std::int64_t p50{0};     //!< median
  std::int64_t p99{0};     //!< 99th percentile
  std::int64_t p999{0};    //!< 99.9th percentile
  std::int64_t max{0};     //!< largest
  std::uint64_t count{0};  //!< how many
};

//! Durations counted in 1 µs bins up to kTimingHistogramBins µs (longer ones in the last bin, the
//! largest kept exactly): a run of any length costs the same fixed memory (512 KiB), and add() is
//! real-time safe. Percentiles are nearest-rank, reported as their bin's upper edge (exact to 1 µs,
//! never below the true value), capped at the largest; one in the last bin is the largest.
class TimingHistogram {
 public:
  //! Bins of 1 µs: durations up to about 65.5 ms are resolved, longer ones counted in the last.
  static constexpr std::size_t kBins = 65536;
  //! Counts one duration [ns]; a negative one as 0.
  void add(std::int64_t ns) noexcept;
  //! The percentiles of everything added.
  TimingSummary summary() const noexcept;
  //! Forgets everything added.
  void clear() noexcept;

 private:
  std::array<std::uint64_t, kBins> bins_{};
  std::uint64_t count_{0};
  std::int64_t max_{0};
};

}  // namespace grindforce::runtime

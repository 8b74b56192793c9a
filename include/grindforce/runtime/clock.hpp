#pragma once
//! \file clock.hpp
//! \brief The runtime's clock: CLOCK_MONOTONIC in ns, and sleeping to an absolute deadline.

#include <cstdint>

namespace grindforce::runtime {

//! The monotonic clock [ns].
std::int64_t monotonic_ns() noexcept;

//! Sleeps until the absolute monotonic time `ns` (clock_nanosleep, TIMER_ABSTIME), resuming after signals.
void sleep_until(std::int64_t ns) noexcept;

}  // namespace grindforce::runtime

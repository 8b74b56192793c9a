#include "grindforce/runtime/clock.hpp"

#include <time.h>

#include <cerrno>

namespace grindforce::runtime {
namespace {

constexpr std::int64_t kNsPerS = 1000000000;

// a CLOCK_MONOTONIC time in ns as a timespec
timespec to_timespec(std::int64_t ns) noexcept {
  timespec t{};
  t.tv_sec = static_cast<time_t>(ns / kNsPerS);
  t.tv_nsec = static_cast<long>(ns % kNsPerS);
  return t;
}

}  // namespace

std::int64_t monotonic_ns() noexcept {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return static_cast<std::int64_t>(t.tv_sec) * kNsPerS + t.tv_nsec;
}

void sleep_until(std::int64_t ns) noexcept {
  const timespec t = to_timespec(ns);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &t, nullptr) == EINTR) {
  }
}

}  // namespace grindforce::runtime

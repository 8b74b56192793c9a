#include "grindforce/runtime/run_stats.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "grindforce/io/json.hpp"

namespace grindforce::runtime {

void TimingHistogram::add(std::int64_t ns) noexcept {
  // the 1 us bin, the last for anything longer; the largest exactly
  const std::int64_t clamped = std::max<std::int64_t>(ns, 0);
  const auto bin = std::min<std::uint64_t>(static_cast<std::uint64_t>(clamped) / 1000u, kBins - 1);
  ++bins_[bin];
  max_ = count_ == 0 ? clamped : std::max(max_, clamped);
  ++count_;
}

TimingSummary TimingHistogram::summary() const noexcept {
  TimingSummary s;
  s.count = count_;
  s.max = max_;
  if (count_ == 0) return s;
  // nearest rank: the first bin whose cumulative count reaches ceil(q n), at its upper edge
  const auto rank = [&](double q) {
    const auto target = std::max<std::uint64_t>(1,
                                                static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(count_))));
    std::uint64_t seen = 0;
    for (std::size_t b = 0; b < kBins; ++b) {
      seen += bins_[b];
      if (seen >= target)
        return b + 1 == kBins ? max_ : std::min<std::int64_t>(static_cast<std::int64_t>(b + 1) * 1000 - 1, max_);
    }
    return max_;
  };
  s.p50 = rank(0.5);
  s.p99 = rank(0.99);
  s.p999 = rank(0.999);
  return s;
}

void TimingHistogram::clear() noexcept {
  bins_.fill(0);
  count_ = 0;
  max_ = 0;
}

namespace {
// one timing summary as a JSON object
std::string timing_json(const TimingSummary& t) {
  return fmt::format(R"({{"count": {}, "p50_ns": {}, "p99_ns": {}, "p99_9_ns": {}, "max_ns": {}}})", t.count, t.p50,
                     t.p99, t.p999, t.max);
}
}  // namespace

namespace {
// one link's packet counts as a JSON object
std::string counters_json(const LinkCounters& c) {
  return fmt::format(R"({{"received": {}, "lost": {}, "late": {}, "malformed": {}, "foreign": {}}})", c.received, c.lost,
                     c.late, c.malformed, c.foreign);
}
// one link's packet counts as text
std::string counters_text(const LinkCounters& c) {
  return fmt::format("received {}, lost {}, late {}, malformed {}, foreign {}", c.received, c.lost, c.late, c.malformed,
                     c.foreign);
}
}  // namespace

std::string stats_json(const RunStats& s) {
  // a number, or null when there is none
  const auto number_or_null = [](bool have, double v) { return have ? fmt::format("{:.6f}", v) : std::string("null"); };
  return fmt::format(
      "{{\n  \"cycles\": {},\n  \"period\": {},\n  \"period_jitter_p99_us\": {:.3f},\n  \"wakeup\": {},\n"
      "  \"latency\": {},\n  \"deadline_misses\": {},\n"
      "  \"packets\": {{\"sensor\": {}, \"robot\": {}}},\n  \"robot_late_answers\": {},\n"
      "  \"stale_cycles\": {},\n  \"log_overflows\": {},\n  \"log_error\": {},\n  \"realtime_scheduling\": {},\n"
      "  \"memory_locked\": {},\n  \"contact_losses\": {},\n  \"interrupted\": {},\n  \"final_state\": \"{}\",\n"
      "  \"fault\": \"{}\",\n  \"fault_cycle\": {},\n  \"last_valid_sample_age_ms\": {},\n"
      "  \"f_measured_final_samples\": {},\n  \"f_measured_final_mean_N\": {},\n  \"tare_samples\": {},\n"
      "  \"tare_bias_N\": {:.6f}\n}}\n",
      s.cycles, timing_json(s.period), static_cast<double>(s.period_jitter_p99_ns) / 1e3, timing_json(s.wakeup),
      timing_json(s.latency), s.deadline_misses, counters_json(s.sensor_packets), counters_json(s.robot_packets),
      s.robot_late_answers, s.stale_cycles, s.log_overflows, s.log_error.empty() ? "null" : io::json_string(s.log_error),
      s.realtime_scheduling, s.memory_locked, s.contact_losses, s.interrupted, to_string(s.final_state),
      to_string(s.fault), s.fault_cycle,
      number_or_null(s.sensor_sample_age_ns >= 0, static_cast<double>(s.sensor_sample_age_ns) / 1e6),
      s.f_measured_final_samples, number_or_null(std::isfinite(s.f_measured_final_mean), s.f_measured_final_mean),
      s.tare_samples, s.tare_bias);
}

std::string stats_text(const RunStats& s) {
  const auto us = [](std::int64_t ns) { return static_cast<double>(ns) / 1e3; };
  return fmt::format(
      "cycles {}, deadline misses {}\n"
      "period us: p50 {:.1f}, p99 {:.1f}, p99.9 {:.1f}, max {:.1f}\n"
      "robot latency us: p50 {:.1f}, p99 {:.1f}, p99.9 {:.1f}, max {:.1f} ({} reports)\n"
      "sensor packets: {}; stale cycles {}\n"
      "robot packets: {}; late answers the robot counted {}; log overflows {}\n"
      "wake-up us: p50 {:.1f}, p99 {:.1f}, max {:.1f}; period jitter p99 {:.1f} us\n"
      "realtime: SCHED_FIFO {}, mlockall {}; supervisor {} (fault {}{}){}; contact losses {}\n"
      "mean measured force over the last 0.5 s: {:.3f} N ({} valid samples); last valid sample {} before the end\n"
      "{}",
      s.cycles, s.deadline_misses, us(s.period.p50), us(s.period.p99), us(s.period.p999), us(s.period.max),
      us(s.latency.p50), us(s.latency.p99), us(s.latency.p999), us(s.latency.max), s.latency.count,
      counters_text(s.sensor_packets), s.stale_cycles, counters_text(s.robot_packets), s.robot_late_answers,
      s.log_overflows, us(s.wakeup.p50), us(s.wakeup.p99), us(s.wakeup.max), us(s.period_jitter_p99_ns),
      s.realtime_scheduling ? "yes" : "no", s.memory_locked ? "yes" : "no", to_string(s.final_state), to_string(s.fault),
      s.fault == FaultCause::none ? "" : fmt::format(" at cycle {}", s.fault_cycle), s.interrupted ? ", interrupted" : "",
      s.contact_losses, s.f_measured_final_mean, s.f_measured_final_samples,
      s.sensor_sample_age_ns < 0 ? std::string("none")
                                 : fmt::format("{:.1f} ms", static_cast<double>(s.sensor_sample_age_ns) / 1e6),
      s.tare_samples == 0
          ? std::string()
          : fmt::format("tare at the start: bias {:.4f} N removed ({} samples)\n", s.tare_bias, s.tare_samples));
}

}  // namespace grindforce::runtime

#include "grindforce/runtime/run_stats.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace grindforce::runtime {

TimingSummary summarise(std::vector<std::int64_t>& values) {
  TimingSummary s;
  s.count = values.size();
  if (values.empty()) return s;
  std::sort(values.begin(), values.end());
  // nearest rank: the smallest value with at least q of the values at or below it
  const auto rank = [&](double q) {
    const auto i = static_cast<std::size_t>(std::ceil(q * static_cast<double>(values.size())));
    return values[std::clamp<std::size_t>(i, 1, values.size()) - 1];
  };
  s.p50 = rank(0.5);
  s.p99 = rank(0.99);
  s.p999 = rank(0.999);
  s.max = values.back();
  return s;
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
  return fmt::format(
      "{{\n  \"cycles\": {},\n  \"period\": {},\n  \"latency\": {},\n  \"deadline_misses\": {},\n"
      "  \"packets\": {{\"sensor\": {}, \"robot\": {}}},\n  \"robot_late_answers\": {},\n"
      "  \"stale_cycles\": {},\n  \"log_overflows\": {},\n  \"realtime_scheduling\": {},\n  \"memory_locked\": {},\n"
      "  \"contact_losses\": {},\n  \"final_state\": \"{}\",\n  \"fault\": \"{}\",\n  \"fault_cycle\": {},\n  \"f_measured_final_mean_N\": {:.6f}\n}}\n",
      s.cycles, timing_json(s.period), timing_json(s.latency), s.deadline_misses, counters_json(s.sensor_packets),
      counters_json(s.robot_packets), s.robot_late_answers, s.stale_cycles, s.log_overflows, s.realtime_scheduling,
      s.memory_locked, s.contact_losses, to_string(s.final_state), to_string(s.fault), s.fault_cycle,
      s.f_measured_final_mean);
}

std::string stats_text(const RunStats& s) {
  const auto us = [](std::int64_t ns) { return static_cast<double>(ns) / 1e3; };
  return fmt::format(
      "cycles {}, deadline misses {}\n"
      "period us: p50 {:.1f}, p99 {:.1f}, p99.9 {:.1f}, max {:.1f}\n"
      "robot latency us: p50 {:.1f}, p99 {:.1f}, p99.9 {:.1f}, max {:.1f} ({} reports)\n"
      "sensor packets: {}; stale cycles {}\n"
      "robot packets: {}; late answers the robot counted {}; log overflows {}\n"
      "realtime: SCHED_FIFO {}, mlockall {}; supervisor {} (fault {}{}); contact losses {}\n"
      "mean measured force over the last 0.5 s: {:.3f} N\n",
      s.cycles, s.deadline_misses, us(s.period.p50), us(s.period.p99), us(s.period.p999), us(s.period.max),
      us(s.latency.p50), us(s.latency.p99), us(s.latency.p999), us(s.latency.max), s.latency.count,
      counters_text(s.sensor_packets), s.stale_cycles, counters_text(s.robot_packets), s.robot_late_answers,
      s.log_overflows, s.realtime_scheduling ? "yes" : "no", s.memory_locked ? "yes" : "no", to_string(s.final_state),
      to_string(s.fault), s.fault == FaultCause::none ? "" : fmt::format(" at cycle {}", s.fault_cycle), s.contact_losses,
      s.f_measured_final_mean);
}

}  // namespace grindforce::runtime

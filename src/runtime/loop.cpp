#include "grindforce/runtime/loop.hpp"

#include <fmt/format.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <time.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <thread>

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

// sleeps until the absolute monotonic time `ns`, resuming after signals
void sleep_until(std::int64_t ns) noexcept {
  const timespec t = to_timespec(ns);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &t, nullptr) == EINTR) {
  }
}

// the sample period in ns
std::int64_t period_ns(double ts) { return static_cast<std::int64_t>(std::llround(ts * 1e9)); }

}  // namespace

std::int64_t monotonic_ns() noexcept {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return static_cast<std::int64_t>(t.tv_sec) * kNsPerS + t.tv_nsec;
}

RealtimeResult enable_realtime(int priority) noexcept {
  RealtimeResult r;
  // SCHED_FIFO for this thread
  sched_param param{};
  param.sched_priority = priority;
  const int e = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
  r.scheduling = e == 0;
  if (!r.scheduling) r.warning += fmt::format("SCHED_FIFO {} not permitted ({}); ", priority, std::strerror(e));
  // every page resident, now and later
  r.memory_locked = mlockall(MCL_CURRENT | MCL_FUTURE) == 0;
  if (!r.memory_locked) r.warning += fmt::format("mlockall not permitted ({}); ", std::strerror(errno));
  return r;
}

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

std::string stats_json(const RunStats& s) {
  return fmt::format(
      "{{\n  \"cycles\": {},\n  \"period\": {},\n  \"latency\": {},\n  \"deadline_misses\": {},\n"
      "  \"packets\": {{\"received\": {}, \"lost\": {}, \"late\": {}, \"malformed\": {}, \"foreign\": {}}},\n"
      "  \"stale_cycles\": {},\n  \"log_overflows\": {},\n  \"realtime_scheduling\": {},\n  \"memory_locked\": {},\n"
      "  \"contact_losses\": {},\n  \"final_state\": \"{}\",\n  \"fault\": \"{}\",\n  \"fault_cycle\": {},\n  \"f_measured_final_mean_N\": {:.6f}\n}}\n",
      s.cycles, timing_json(s.period), timing_json(s.latency), s.deadline_misses, s.packets_received, s.packets_lost,
      s.packets_late, s.packets_malformed, s.packets_foreign, s.stale_cycles, s.log_overflows, s.realtime_scheduling,
      s.memory_locked, s.contact_losses, to_string(s.final_state), to_string(s.fault), s.fault_cycle,
      s.f_measured_final_mean);
}

std::string stats_text(const RunStats& s) {
  const auto us = [](std::int64_t ns) { return static_cast<double>(ns) / 1e3; };
  return fmt::format(
      "cycles {}, deadline misses {}\n"
      "period us: p50 {:.1f}, p99 {:.1f}, p99.9 {:.1f}, max {:.1f}\n"
      "command round trip us: p50 {:.1f}, p99 {:.1f}, p99.9 {:.1f}, max {:.1f} ({} echoes)\n"
      "packets: received {}, lost {}, late {}, malformed {}, foreign {}; stale cycles {}; log overflows {}\n"
      "realtime: SCHED_FIFO {}, mlockall {}; supervisor {} (fault {}{}); contact losses {}\n"
      "mean measured force over the last 0.5 s: {:.3f} N\n",
      s.cycles, s.deadline_misses, us(s.period.p50), us(s.period.p99), us(s.period.p999), us(s.period.max),
      us(s.latency.p50), us(s.latency.p99), us(s.latency.p999), us(s.latency.max), s.latency.count, s.packets_received,
      s.packets_lost, s.packets_late, s.packets_malformed, s.packets_foreign, s.stale_cycles, s.log_overflows,
      s.realtime_scheduling ? "yes" : "no", s.memory_locked ? "yes" : "no", to_string(s.final_state), to_string(s.fault),
      s.fault == FaultCause::none ? "" : fmt::format(" at cycle {}", s.fault_cycle), s.contact_losses,
      s.f_measured_final_mean);
}

RuntimeLoop::RuntimeLoop(const RuntimeConfig& config, const sim::Scenario& scenario, UdpSocket socket,
                         const sockaddr_in& server)
    : config_(config), socket_(std::move(socket)), server_(server) {
  // controller and supervisor at the scenario's sample time
  const sim::ControllerSpec* spec = scenario.find_controller(config.controller);
  if (spec == nullptr)
    throw std::invalid_argument(fmt::format("scenario {} has no controller '{}'", scenario.name, config.controller));
  ts_ = scenario.sample_time;
  force_ = scenario.force;
  x_reference_ = 0.0 - scenario.plant.gap;
  ImpedanceParams params = spec->params;
  params.ts = ts_;
  controller_.configure(params);
  SafetyParams safety = config.safety;
  safety.ts = ts_;
  safety.timeout_cycles = std::max(1, static_cast<int>(std::lround(config.sensor_timeout_ms * 1e-3 / ts_)));
  safety.robot_timeout_cycles = std::max(1, static_cast<int>(std::lround(config.robot_timeout_ms * 1e-3 / ts_)));
  safety.hold_cycles = std::max(0, static_cast<int>(std::lround(config.hold_ms * 1e-3 / ts_)));
  supervisor_.configure(safety);
  controller_.reset(0.0);
  supervisor_.reset(x_reference_);
  // every per-cycle buffer sized once, here
  const auto cycles = static_cast<std::size_t>(std::ceil(config.duration / ts_)) + 16;
  periods_.reserve(cycles);
  latencies_.reserve(cycles);
  forces_.assign(static_cast<std::size_t>(std::llround(0.5 / ts_)), 0.0);
}

bool RuntimeLoop::drain() noexcept {
  std::array<std::uint8_t, 256> buffer{};
  sockaddr_in from{};
  bool fresh = false;
  for (;;) {
    const long n = socket_.receive(buffer, from);
    if (n < 0) return fresh;
    // only the configured server may talk to us
    if (!same_peer(from, server_)) {
      ++stats_.packets_foreign;
      continue;
    }
    // a datagram longer than the buffer is no record of ours
    if (n > static_cast<long>(buffer.size())) {
      ++stats_.packets_malformed;
      continue;
    }
    const std::span<const std::uint8_t> datagram(buffer.data(), static_cast<std::size_t>(n));
    if (peek_magic(datagram) == kStateMagic) {
      RobotStatePacket state;
      if (decode(datagram, state) != DecodeResult::ok) {
        ++stats_.packets_malformed;
        continue;
      }
      state_seen_ = true;
      last_latency_ns_ = monotonic_ns() - static_cast<std::int64_t>(state.command_timestamp_ns);
      if (latencies_.size() < latencies_.capacity()) latencies_.push_back(last_latency_ns_);
      continue;
    }
    WrenchPacket w;
    if (decode(datagram, w) != DecodeResult::ok) {
      ++stats_.packets_malformed;
      continue;
    }
    // sequence bookkeeping: newer ones are used, older or repeated ones are late
    const auto ahead = static_cast<std::int32_t>(w.sequence - last_sequence_);
    if (have_wrench_ && ahead <= 0) {
      ++stats_.packets_late;
      continue;
    }
    const std::uint32_t gap = have_wrench_ ? static_cast<std::uint32_t>(ahead) - 1 : 0;
    stats_.packets_lost += gap;
    gap_ = std::max(gap_, gap);
    have_wrench_ = true;
    last_sequence_ = w.sequence;
    wrench_ = w;
    ++stats_.packets_received;
    fresh = true;
  }
}

bool RuntimeLoop::wait_for_sensor() {
  // poll at the loop's rate until the first wrench; not part of the real-time loop
  const std::int64_t until = monotonic_ns() + static_cast<std::int64_t>(config_.startup_timeout * 1e9);
  while (monotonic_ns() < until) {
    if (drain()) {
      // records the kernel dropped while nobody read count as the start's, not the run's
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
      drain();
      stats_ = RunStats{};
      stats_.packets_received = 1;
      return true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return false;
}

void RuntimeLoop::cycle(std::int64_t now_ns) noexcept {
  // timing of this cycle
  if (cycle_ == 0) {
    start_ns_ = now_ns;
    last_start_ns_ = now_ns;
  }
  const std::int64_t period = now_ns - last_start_ns_;
  last_start_ns_ = now_ns;
  if (cycle_ > 0 && periods_.size() < periods_.capacity()) periods_.push_back(period);
  const double t = static_cast<double>(cycle_) * ts_;
  // the newest force, then the control step on it
  gap_ = 0;
  state_seen_ = false;
  const bool fresh = drain();
  robot_silent_ = state_seen_ ? 0 : robot_silent_ + 1;
  if (!fresh) ++stats_.stale_cycles;
  const double f_measured = wrench_.wrench[2];
  const double f_desired = force_.at(t);
  const Status status = controller_.step(f_desired, f_measured);
  // the supervisor shapes the command
  SafetyInput in;
  in.fresh = fresh;
  in.sequence_gap = gap_;
  in.robot_silent_cycles = robot_silent_;
  in.sensor_error = wrench_.status != 0;
  in.f_measured = f_measured;
  in.f_desired = f_desired;
  in.dx = controller_.state().dx;
  in.x_reference = x_reference_;
  in.controller_status = status;
  const double x_command = supervisor_.step(in);
  // send it
  CommandPacket command;
  command.sequence = command_sequence_++;
  command.timestamp_ns = static_cast<std::uint64_t>(monotonic_ns());
  command.x_command = x_command;
  std::array<std::uint8_t, kCommandSize> bytes{};
  encode(command, bytes);
  socket_.send_to(bytes, server_);
  // log it
  forces_[cycle_ % forces_.size()] = f_measured;
  if (writer_ != nullptr) {
    const ImpedanceState& c = controller_.state();
    writer_->push({cycle_, t, f_desired, c.f_reference, f_measured, x_reference_, x_command, c.dx, c.gamma,
                   cycle_ == 0 ? 0 : period, last_latency_ns_, supervisor_.state(), supervisor_.cause()});
  }
  ++cycle_;
}

RunStats RuntimeLoop::run(const std::atomic<bool>* stop) {
  // absolute deadlines, one period apart; a late cycle skips the deadlines it missed
  const std::int64_t period = period_ns(ts_);
  const auto cycles = static_cast<std::uint64_t>(std::llround(config_.duration / ts_));
  std::int64_t deadline = monotonic_ns();
  for (std::uint64_t k = 0; k < cycles; ++k) {
    if (stop != nullptr && stop->load(std::memory_order_relaxed)) break;
    sleep_until(deadline);
    cycle(monotonic_ns());
    deadline += period;
    const std::int64_t end = monotonic_ns();
    if (end > deadline) {
      ++stats_.deadline_misses;
      while (deadline < end) deadline += period;
    }
  }
  // the summary
  stats_.cycles = cycle_;
  stats_.period = summarise(periods_);
  stats_.latency = summarise(latencies_);
  stats_.final_state = supervisor_.state();
  stats_.fault = supervisor_.cause();
  stats_.fault_cycle = supervisor_.fault_cycle();
  stats_.contact_losses = supervisor_.contact_losses();
  const std::size_t n = std::min<std::size_t>(forces_.size(), cycle_);
  double sum = 0.0;
  for (std::size_t i = 0; i < n; ++i) sum += forces_[i];
  stats_.f_measured_final_mean = n > 0 ? sum / static_cast<double>(n) : 0.0;
  if (writer_ != nullptr) stats_.log_overflows = writer_->overflows();
  return stats_;
}

SimServer::SimServer(const RuntimeConfig& config, const sim::Scenario& scenario, UdpSocket socket,
                     const sockaddr_in& controller)
    : config_(config), socket_(std::move(socket)), controller_(controller) {
  // the scenario's 1-D plant, at rest at the reference
  if (scenario.plant.model != sim::PlantModel::one_d)
    throw std::invalid_argument("sim-server serves the 1-D plant only (plant.model: 1d)");
  ts_ = scenario.sample_time;
  seed_ = scenario.seed;
  robot_.configure(scenario.plant.robot, ts_);
  environment_.configure(scenario.plant.environment, ts_);
  sensor_.configure(scenario.sensor, ts_);
  x_ = 0.0 - scenario.plant.gap;
  x_command_ = x_;
  robot_.reset(x_);
  environment_.reset(x_);
  sensor_.reset(seed_, 0.0);
}

void SimServer::cycle(std::int64_t now_ns) noexcept {
  // the newest command from the controller; each one answered with the robot's state
  std::array<std::uint8_t, 256> buffer{};
  sockaddr_in from{};
  for (;;) {
    const long n = socket_.receive(buffer, from);
    if (n < 0) break;
    CommandPacket c;
    if (!same_peer(from, controller_) || n > 256 ||
        decode(std::span<const std::uint8_t>(buffer.data(), static_cast<std::size_t>(n)), c) != DecodeResult::ok) {
      ++dropped_;
      continue;
    }
    if (have_command_ && static_cast<std::int32_t>(c.sequence - last_command_sequence_) <= 0) continue;
    have_command_ = true;
    last_command_sequence_ = c.sequence;
    last_command_ns_ = now_ns;
    x_command_ = c.x_command;
    ++commands_;
    RobotStatePacket s;
    s.sequence = state_sequence_++;
    s.timestamp_ns = static_cast<std::uint64_t>(monotonic_ns());
    s.command_sequence = c.sequence;
    s.command_timestamp_ns = c.timestamp_ns;
    s.x_measured = x_;
    std::array<std::uint8_t, kStateSize> bytes{};
    encode(s, bytes);
    socket_.send_to(bytes, controller_);
  }
  // the plant: move, touch, measure, stream
  x_ = robot_.step(x_command_);
  const double t = static_cast<double>(k_++) * ts_;
  const double f_measured = sensor_.measure(environment_.contact_force(x_, t));
  WrenchPacket w;
  w.sequence = sequence_++;
  w.timestamp_ns = static_cast<std::uint64_t>(monotonic_ns());
  w.wrench[2] = f_measured;
  std::array<std::uint8_t, kWrenchSize> bytes{};
  encode(w, bytes);
  socket_.send_to(bytes, controller_);
}

void SimServer::run(const std::atomic<bool>* stop) {
  // absolute deadlines, until stopped, idle after the last command, or out of time
  const std::int64_t period = period_ns(ts_);
  const std::int64_t start = monotonic_ns();
  const auto idle = static_cast<std::int64_t>(config_.server_idle_timeout * 1e9);
  const auto limit = static_cast<std::int64_t>(config_.server_max_duration * 1e9);
  std::int64_t deadline = start;
  for (;;) {
    if (stop != nullptr && stop->load(std::memory_order_relaxed)) return;
    sleep_until(deadline);
    const std::int64_t now = monotonic_ns();
    cycle(now);
    if (now - start > limit || (have_command_ && now - last_command_ns_ > idle)) return;
    deadline += period;
    while (deadline < monotonic_ns()) deadline += period;
  }
}

}  // namespace grindforce::runtime

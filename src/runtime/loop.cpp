#include "grindforce/runtime/loop.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <thread>

#include "grindforce/io/calibration_io.hpp"
#include "grindforce/io/text_file.hpp"
#include "grindforce/runtime/protocols.hpp"
#include "grindforce/runtime/protocols/grindforce/codec.hpp"

namespace grindforce::runtime {
namespace {

// polls that may drain the sensor's backlog at the end of start-up (a socket's buffer holds a few
// hundred records)
constexpr int kMaxDrainPolls = 64;

}  // namespace

RuntimeLoop::RuntimeLoop(const RuntimeConfig& config, const RuntimeParams& params, std::unique_ptr<SensorLink> sensor,
                         std::unique_ptr<RobotLink> robot, std::unique_ptr<PoseReference> pose)
    : config_(config), sensor_(std::move(sensor)), robot_(std::move(robot)), pose_(std::move(pose)) {
  // the links
  if (!sensor_ || !robot_) throw std::invalid_argument("the runtime needs a sensor link and a robot link");
  if (config.robot.command == CommandMode::pose && !pose_)
    throw std::invalid_argument("robot.command: pose needs the scenario's path as poses (an arm scenario)");
  // controller and supervisor at the law's sample time
  params.validate();
  check_run(config, params, params.name == "config" ? "control" : params.name + "'s " + params.controller);
  ts_ = params.law.ts;
  force_ = params.force;
  x_reference_ = params.x_start;
  controller_.configure(params.law);
  SafetyParams safety = config.safety;
  safety.ts = ts_;
  safety.timeout_cycles = std::max(1, static_cast<int>(std::lround(config.sensor_timeout_ms * 1e-3 / ts_)));
  safety.robot_timeout_cycles = std::max(1, static_cast<int>(std::lround(config.robot_timeout_ms * 1e-3 / ts_)));
  safety.hold_cycles = std::max(0, static_cast<int>(std::lround(config.hold_ms * 1e-3 / ts_)));
  supervisor_.configure(safety);
  controller_.reset(0.0);
  supervisor_.reset(x_reference_);
  // the weight and drift, from a `grindforce calibrate` file
  if (!config.calibration.empty()) {
    std::string text;
    try {
      text = io::read_text_file(config.calibration, io::kMaxCalibrationBytes, "calibration");
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(fmt::format("gravity.calibration: {}", e.what()));
    }
    compensator_.emplace();
    compensator_->configure(io::parse_calibration_yaml(text, config.calibration));
  }
  // every per-cycle buffer sized once, here, whatever the run's length
  periods_ = std::make_unique<TimingHistogram>();
  latencies_ = std::make_unique<TimingHistogram>();
  wakeups_ = std::make_unique<TimingHistogram>();
  forces_.assign(static_cast<std::size_t>(std::llround(0.5 / ts_)), 0.0);
}

std::string RuntimeLoop::wait_for_hardware(const std::atomic<bool>* stop) {
  // poll every millisecond until both ends have spoken; nothing is commanded before the robot has
  // said where it is, then the start-up move takes it to the start at the retract speed
  const std::int64_t until = monotonic_ns() + static_cast<std::int64_t>(config_.startup_timeout * 1e9);
  const double step = std::min(config_.safety.retract_speed, config_.safety.command_rate_limit) * 1e-3;
  bool wrench = false, report = false, located = false;
  double x_move = x_reference_;
  for (int k = 0; monotonic_ns() < until; ++k) {
    // an operator's stop ends the wait at once: the robot stays where the move had taken it
    if (stop != nullptr && stop->load(std::memory_order_relaxed)) return "interrupted while waiting for the hardware";
    // the request to stream, again every 100 ms until the sensor answers
    if (!wrench && k % 100 == 0) sensor_->start();
    std::uint32_t gap = 0;
    if (sensor_->poll(wrench_, gap)) {
      wrench = true;
      if (!wrench_.error) last_valid_ns_ = monotonic_ns();
    }
    if (robot_->poll(feedback_)) {
      report = report || feedback_.pose_valid || !compensator_;
      // where the robot is when it first reports: the move starts there, and only from near the start
      if (!located) {
        located = true;
        x_move = feedback_.x_measured;
        if (!std::isfinite(x_move) || std::abs(x_move - x_reference_) > config_.start_move_limit)
          return fmt::format(
              "the robot reports x = {} m, {} m from the start x_start = {} m: more than safety.start_move_limit = {} "
              "m; nothing was commanded (jog the robot nearer the start, or correct x_start)",
              x_move, std::abs(x_move - x_reference_), x_reference_, config_.start_move_limit);
      }
    }
    have_pose_ = have_pose_ || feedback_.pose_valid;
    path_t_ = 0.0;
    // once located, the robot is commanded every cycle (RSI needs its answer): held where it
    // reported until the sensor has spoken, then moved to the start under the force limit
    if (located && wrench) {
      double f = 0.0;
      if (pressing_force(wrench_, f) == Status::ok && std::abs(f) > config_.safety.force_limit)
        return fmt::format(
            "a force of {} N during the start-up move (at x = {} m, toward x_start = {} m) is above safety.force_limit "
            "= {} N; stopped there",
            f, x_move, x_reference_, config_.safety.force_limit);
      const double left = x_reference_ - x_move;
      x_move = std::abs(left) <= step ? x_reference_ : x_move + std::copysign(step, left);
    }
    if (located) command(0.0, x_move);
    if (wrench && report && x_move == x_reference_) {
      // at the start, in free space: the tare, when asked for
      std::uint64_t tared = 0;
      double bias = 0.0;
      if (config_.sensor.tare_ms > 0.0) {
        const std::string failed = tare(stop, tared, bias);
        if (!failed.empty()) return failed;
      }
      // every record that waits is taken now (a backlog left for the run's first cycles would end
      // in a gap where the kernel dropped what overflowed its buffer), and what was dropped while
      // nobody read counts as the start's, not the run's
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
      for (int bite = 0; bite < kMaxDrainPolls; ++bite) {
        sensor_->poll(wrench_, gap);
        if (sensor_->polled().size() < kMaxRecordsPerPoll) break;
      }
      for (int bite = 0; bite < kMaxDrainPolls && robot_->poll(feedback_); ++bite) {
      }
      sensor_->clear_counters();
      robot_->clear_counters();
      stats_ = RunStats{};
      stats_.tare_samples = tared;
      stats_.tare_bias = bias;
      bias_ = bias;
      return {};
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  // what is missing, and what did arrive from where
  const auto seen = [](const Link& link) {
    const LinkCounters& c = link.counters();
    return fmt::format("{} datagrams arrived ({}; {} accepted, {} malformed, {} foreign)", link.sources().total(),
                       link.sources().describe(), c.received, c.malformed, c.foreign);
  };
  if (!wrench)
    return fmt::format("no wrench from {}:{} within {} s: {}", config_.sensor.remote.address, config_.sensor.remote.port,
                       config_.startup_timeout, seen(*sensor_));
  const std::string robot = describe_robot_remote(config_.robot);
  return fmt::format("no {} from the robot at {} within {} s: {}", compensator_ ? "pose" : "state", robot,
                     config_.startup_timeout, seen(*robot_));
}

std::string RuntimeLoop::tare(const std::atomic<bool>* stop, std::uint64_t& samples, double& bias) {
  // every fresh, error-free sample of `tare_ms` at the start, the robot held there
  const auto until = monotonic_ns() + static_cast<std::int64_t>(config_.sensor.tare_ms * 1e6);
  double sum = 0.0, lowest = INFINITY, highest = -INFINITY;
  samples = 0;
  while (monotonic_ns() < until) {
    if (stop != nullptr && stop->load(std::memory_order_relaxed)) return "interrupted while waiting for the hardware";
    std::uint32_t gap = 0;
    sensor_->poll(wrench_, gap);
    robot_->poll(feedback_);
    for (const WrenchSample& sample : sensor_->polled()) {
      double f = 0.0;
      if (sample.error || pressing_force(sample, f) != Status::ok || !std::isfinite(f)) continue;
      sum += f;
      lowest = std::min(lowest, f);
      highest = std::max(highest, f);
      ++samples;
    }
    command(0.0, x_reference_);
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  // a tare in contact, or of a sensor that moved while it was taken, would bias the whole run
  if (samples == 0)
    return fmt::format("no valid wrench during the tare at the start (sensor.tare_ms = {} ms)", config_.sensor.tare_ms);
  bias = sum / static_cast<double>(samples);
  if (std::abs(bias) > config_.safety.contact_force || highest - lowest > 2.0 * config_.safety.contact_force)
    return fmt::format(
        "the tare at x_start = {} m read {:.3f} N on average ({:.3f} to {:.3f} N over {} samples): more than "
        "safety.contact_force = {} N off zero or apart, so the tool is not in free space or the sensor is not at "
        "rest; nothing was tared",
        x_reference_, bias, lowest, highest, samples, config_.safety.contact_force);
  return {};
}

Status RuntimeLoop::pressing_force(const WrenchSample& sample, double& f) const noexcept {
  // the raw reading, or the contact wrench at the orientation the robot last reported
  const double sign = config_.sensor.pressing_sign;
  if (!compensator_) {
    f = sign * sample.wrench[2] - bias_;
    return Status::ok;
  }
  if (!have_pose_) return Status::not_configured;
  Wrench raw;
  raw.force = Eigen::Vector3d(sample.wrench[0], sample.wrench[1], sample.wrench[2]);
  raw.torque = Eigen::Vector3d(sample.wrench[3], sample.wrench[4], sample.wrench[5]);
  Wrench contact;
  const Status status = compensator_->compensate(feedback_.sensor_orientation, raw, contact);
  if (status == Status::ok) f = sign * contact.force.z() - bias_;
  return status;
}

std::int64_t RuntimeLoop::command(double t, double x_command) noexcept {
  // along the force axis, or as the pose on the path (the last good one should the reference fail)
  RobotCommand c;
  c.x_command = x_command;
  if (config_.robot.command == CommandMode::pose) {
    c.pose = true;
    pose_->pose(t, x_command, c.position, c.orientation);
    const bool good = c.position.allFinite() && c.orientation.coeffs().allFinite() &&
                      std::abs(c.orientation.norm() - 1.0) <= kQuaternionUnitTolerance;
    if (good) {
      last_pose_ = c;
    } else {
      // the last good pose, or along the axis alone before there was one
      c.pose = last_pose_.pose;
      c.position = last_pose_.position;
      c.orientation = last_pose_.orientation;
    }
  }
  return robot_->send(c);
}

void RuntimeLoop::cycle(std::int64_t now_ns) noexcept {
  // timing of this cycle
  if (cycle_ == 0) last_start_ns_ = now_ns;
  const std::int64_t period = now_ns - last_start_ns_;
  last_start_ns_ = now_ns;
  if (cycle_ > 0) periods_->add(period);
  const double t = static_cast<double>(cycle_) * ts_;
  // the newest wrench and robot report
  std::uint32_t gap = 0;
  const bool fresh = sensor_->poll(wrench_, gap);
  const bool reported = robot_->poll(feedback_);
  robot_silent_ = reported ? 0 : robot_silent_ + 1;
  have_pose_ = have_pose_ || feedback_.pose_valid;
  if (!fresh) ++stats_.stale_cycles;
  stats_.sensor_packets = sensor_->counters();
  stats_.robot_packets = robot_->counters();
  // the pressing force of the newest wrench, then the control step on it
  double f_measured = 0.0;
  const Status compensated = pressing_force(wrench_, f_measured);
  if (compensated != Status::ok) f_measured = std::numeric_limits<double>::quiet_NaN();
  // the force law's step, or the motion source's command as an offset from the reference
  double f_desired = force_.at(t);
  Status status = Status::ok;
  double dx = 0.0;
  std::uint8_t phase = 0;
  if (source_ != nullptr) {
    const MotionCommand m = source_->step(t, f_measured, feedback_.x_measured);
    f_desired = 0.0;
    dx = m.x_command - x_reference_;
    phase = m.phase;
    source_done_ = source_done_ || m.done;
  } else {
    status = controller_.step(f_desired, f_measured);
    dx = controller_.state().dx;
  }
  // every record of this poll for the supervisor, not only the newest: the largest force, and
  // any error status
  double f_peak = 0.0;
  bool sensor_error = wrench_.error;
  for (const WrenchSample& sample : sensor_->polled()) {
    double f = 0.0;
    sensor_error = sensor_error || sample.error;
    if (pressing_force(sample, f) != Status::ok) continue;
    f_peak = std::isfinite(f) ? std::max(f_peak, std::abs(f)) : f;
    if (!std::isfinite(f)) break;
  }
  // the newest sample is valid when fresh, without an error and with a finite force
  const bool valid = fresh && !wrench_.error && compensated == Status::ok && std::isfinite(f_measured);
  if (valid) last_valid_ns_ = now_ns;
  // the supervisor shapes the command
  SafetyInput in;
  in.fresh = fresh;
  in.sequence_gap = gap;
  in.robot_silent_cycles = robot_silent_;
  in.sensor_error = sensor_error;
  in.f_peak = f_peak;
  in.robot_error = feedback_.error;
  in.f_measured = compensated == Status::ok ? f_measured : 0.0;
  in.f_desired = f_desired;
  in.dx = dx;
  in.x_reference = x_reference_;
  in.controller_status = compensated != Status::ok ? compensated : status;
  in.deadlines_missed = missed_;
  missed_ = 0;
  const double x_command = supervisor_.step(in);
  // the path's time stops with a fault: holding or retracting, a pose command does not feed on
  if (supervisor_.state() == SafetyState::active) path_t_ = t;
  const std::int64_t answered = command(path_t_, x_command);
  const std::int64_t latency = answered >= 0 ? answered : reported ? feedback_.latency_ns : -1;
  if (latency >= 0) latencies_->add(latency);
  f_measured_ = f_measured;
  x_command_ = x_command;
  // log it
  forces_[cycle_ % forces_.size()] = valid ? f_measured : std::numeric_limits<double>::quiet_NaN();
  if (writer_ != nullptr) {
    const ImpedanceState& c = controller_.state();
    writer_->push({cycle_, t, f_desired, source_ != nullptr ? 0.0 : c.f_reference, f_measured,
                   feedback_.contact_valid ? feedback_.f_contact : std::numeric_limits<double>::quiet_NaN(), x_reference_,
                   x_command, feedback_.x_measured, dx, source_ != nullptr ? 0.0 : c.gamma, period, latency,
                   supervisor_.state(), supervisor_.cause(), phase});
  }
  ++cycle_;
}

RunStats RuntimeLoop::run(const std::atomic<bool>* stop) {
  // absolute deadlines, one period apart; a late cycle skips the deadlines it missed; in real-time
  // mode the last `spin_us` before each deadline are spun, not slept (a timer's wake-up is late by
  // the kernel's and the hypervisor's latency, a spin by a clock read)
  const auto period = static_cast<std::int64_t>(std::llround(ts_ * 1e9));
  const auto cycles = static_cast<std::uint64_t>(std::llround(config_.duration / ts_));
  const auto spin = config_.realtime ? static_cast<std::int64_t>(std::llround(config_.spin_us * 1e3)) : 0;
  // an operator's stop retracts for at most the retract's own time and a margin of 0.5 s
  const double retract_speed = std::min(config_.safety.retract_speed, config_.safety.command_rate_limit);
  const auto retract_cycles = static_cast<std::uint64_t>(
      std::ceil((config_.safety.retract_distance / retract_speed + config_.hold_ms * 1e-3 + 0.5) / ts_));
  std::uint64_t end = cycles;
  std::int64_t deadline = monotonic_ns();
  for (std::uint64_t k = 0; k < end; ++k) {
    if (!interrupted_ && stop != nullptr && stop->load(std::memory_order_relaxed)) {
      interrupted_ = true;
      supervisor_.interrupt();
      end = k + retract_cycles;
    }
    if (interrupted_ && supervisor_.retracted()) break;
    if (spin > 0) sleep_until(deadline - spin);
    else
      sleep_until(deadline);
    std::int64_t now = monotonic_ns();
    while (now < deadline) now = monotonic_ns();
    wakeups_->add(now - deadline);
    cycle(now);
    // a motion source that has finished ends the run
    if (source_done_) break;
    deadline += period;
    const std::int64_t finished = monotonic_ns();
    if (finished > deadline) {
      ++stats_.deadline_misses;
      while (deadline < finished) {
        deadline += period;
        ++missed_;
      }
    }
  }
  sensor_->stop();
  const std::int64_t ended = monotonic_ns();
  // the summary
  stats_.cycles = cycle_;
  stats_.period = periods_->summary();
  stats_.latency = latencies_->summary();
  stats_.wakeup = wakeups_->summary();
  stats_.period_jitter_p99_ns = stats_.period.count > 0 ? stats_.period.p99 - period : 0;
  stats_.sensor_packets = sensor_->counters();
  stats_.robot_packets = robot_->counters();
  stats_.robot_late_answers = feedback_.late_answers;
  stats_.final_state = supervisor_.state();
  stats_.fault = supervisor_.cause();
  stats_.fault_cycle = supervisor_.fault_cycle();
  stats_.contact_losses = supervisor_.contact_losses();
  stats_.interrupted = interrupted_;
  stats_.sensor_sample_age_ns = last_valid_ns_ > 0 ? ended - last_valid_ns_ : -1;
  // the mean of the valid forces of the last 0.5 s (a cycle without a fresh, error-free,
  // finite sample has none)
  const std::size_t n = std::min<std::size_t>(forces_.size(), cycle_);
  double sum = 0.0;
  std::size_t valid = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(forces_[i])) continue;
    sum += forces_[i];
    ++valid;
  }
  stats_.f_measured_final_samples = valid;
  stats_.f_measured_final_mean = valid > 0 ? sum / static_cast<double>(valid) : std::numeric_limits<double>::quiet_NaN();
  if (writer_ != nullptr) stats_.log_overflows = writer_->overflows();
  return stats_;
}

}  // namespace grindforce::runtime

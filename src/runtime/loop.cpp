#include "grindforce/runtime/loop.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "grindforce/io/calibration_io.hpp"
#include "grindforce/runtime/protocol.hpp"

namespace grindforce::runtime {
RuntimeLoop::RuntimeLoop(const RuntimeConfig& config, const RuntimeParams& params, std::unique_ptr<SensorLink> sensor,
                         std::unique_ptr<RobotLink> robot, std::unique_ptr<PoseReference> pose)
    : config_(config), sensor_(std::move(sensor)), robot_(std::move(robot)), pose_(std::move(pose)) {
  // the links
  if (!sensor_ || !robot_) throw std::invalid_argument("the runtime needs a sensor link and a robot link");
  if (config.robot.command == CommandMode::pose && !pose_)
    throw std::invalid_argument("robot.command: pose needs the scenario's path as poses (an arm scenario)");
  // controller and supervisor at the law's sample time
  params.validate();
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
    std::ifstream in(config.calibration);
    if (!in) throw std::invalid_argument(fmt::format("gravity.calibration: cannot read {}", config.calibration));
    std::ostringstream text;
    text << in.rdbuf();
    compensator_.emplace();
    compensator_->configure(io::parse_calibration_yaml(text.str(), config.calibration));
  }
  // every per-cycle buffer sized once, here
  const auto cycles = static_cast<std::size_t>(std::ceil(config.duration / ts_)) + 16;
  periods_.reserve(cycles);
  latencies_.reserve(cycles);
  forces_.assign(static_cast<std::size_t>(std::llround(0.5 / ts_)), 0.0);
}

std::string RuntimeLoop::wait_for_hardware() {
  // poll at the loop's rate, holding the start position, until both ends have spoken
  const std::int64_t until = monotonic_ns() + static_cast<std::int64_t>(config_.startup_timeout * 1e9);
  bool wrench = false, report = false;
  for (int k = 0; monotonic_ns() < until; ++k) {
    // the request to stream, again every 100 ms until the sensor answers
    if (!wrench && k % 100 == 0) sensor_->start();
    std::uint32_t gap = 0;
    wrench = sensor_->poll(wrench_, gap) || wrench;
    if (robot_->poll(feedback_)) report = report || feedback_.pose_valid || !compensator_;
    have_pose_ = have_pose_ || feedback_.pose_valid;
    command(0.0, x_reference_);
    path_t_ = 0.0;
    if (wrench && report) {
      // records the kernel dropped while nobody read count as the start's, not the run's
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
      sensor_->poll(wrench_, gap);
      robot_->poll(feedback_);
      sensor_->clear_counters();
      robot_->clear_counters();
      stats_ = RunStats{};
      return {};
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  if (!wrench)
    return fmt::format("no wrench from {}:{} within {} s", config_.sensor.remote.address, config_.sensor.remote.port,
                       config_.startup_timeout);
  return fmt::format("no {} from the robot at {}:{} within {} s", compensator_ ? "pose" : "state",
                     config_.robot.remote.address, config_.robot.remote.port, config_.startup_timeout);
}

Status RuntimeLoop::pressing_force(double& f) const noexcept {
  // the raw reading, or the contact wrench at the orientation the robot last reported
  const double sign = config_.sensor.pressing_sign;
  if (!compensator_) {
    f = sign * wrench_.wrench[2];
    return Status::ok;
  }
  if (!have_pose_) return Status::not_configured;
  Wrench raw;
  raw.force = Eigen::Vector3d(wrench_.wrench[0], wrench_.wrench[1], wrench_.wrench[2]);
  raw.torque = Eigen::Vector3d(wrench_.wrench[3], wrench_.wrench[4], wrench_.wrench[5]);
  Wrench contact;
  const Status status = compensator_->compensate(feedback_.sensor_orientation, raw, contact);
  if (status == Status::ok) f = sign * contact.force.z();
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
  if (cycle_ > 0 && periods_.size() < periods_.capacity()) periods_.push_back(period);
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
  // the pressing force, then the control step on it
  double f_measured = 0.0;
  const Status compensated = pressing_force(f_measured);
  if (compensated != Status::ok) f_measured = std::numeric_limits<double>::quiet_NaN();
  const double f_desired = force_.at(t);
  const Status status = controller_.step(f_desired, f_measured);
  // the supervisor shapes the command
  SafetyInput in;
  in.fresh = fresh;
  in.sequence_gap = gap;
  in.robot_silent_cycles = robot_silent_;
  in.sensor_error = wrench_.error;
  in.robot_error = feedback_.error;
  in.f_measured = compensated == Status::ok ? f_measured : 0.0;
  in.f_desired = f_desired;
  in.dx = controller_.state().dx;
  in.x_reference = x_reference_;
  in.controller_status = compensated != Status::ok ? compensated : status;
  const double x_command = supervisor_.step(in);
  // the path's time stops with a fault: holding or retracting, a pose command does not feed on
  if (supervisor_.state() == SafetyState::active) path_t_ = t;
  const std::int64_t answered = command(path_t_, x_command);
  const std::int64_t latency = answered >= 0 ? answered : reported ? feedback_.latency_ns : -1;
  if (latency >= 0 && latencies_.size() < latencies_.capacity()) latencies_.push_back(latency);
  f_measured_ = f_measured;
  x_command_ = x_command;
  // log it
  forces_[cycle_ % forces_.size()] = f_measured;
  if (writer_ != nullptr) {
    const ImpedanceState& c = controller_.state();
    writer_->push({cycle_, t, f_desired, c.f_reference, f_measured,
                   feedback_.contact_valid ? feedback_.f_contact : std::numeric_limits<double>::quiet_NaN(), x_reference_,
                   x_command, c.dx, c.gamma, period, latency, supervisor_.state(), supervisor_.cause()});
  }
  ++cycle_;
}

RunStats RuntimeLoop::run(const std::atomic<bool>* stop) {
  // absolute deadlines, one period apart; a late cycle skips the deadlines it missed
  const auto period = static_cast<std::int64_t>(std::llround(ts_ * 1e9));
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
  sensor_->stop();
  // the summary
  stats_.cycles = cycle_;
  stats_.period = summarise(periods_);
  stats_.latency = summarise(latencies_);
  stats_.sensor_packets = sensor_->counters();
  stats_.robot_packets = robot_->counters();
  stats_.robot_late_answers = feedback_.late_answers;
  stats_.final_state = supervisor_.state();
  stats_.fault = supervisor_.cause();
  stats_.fault_cycle = supervisor_.fault_cycle();
  stats_.contact_losses = supervisor_.contact_losses();
  // the mean of the finite forces of the last 0.5 s (a cycle that could not compensate has none)
  const std::size_t n = std::min<std::size_t>(forces_.size(), cycle_);
  double sum = 0.0;
  std::size_t finite = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(forces_[i])) continue;
    sum += forces_[i];
    ++finite;
  }
  stats_.f_measured_final_mean = finite > 0 ? sum / static_cast<double>(finite) : 0.0;
  if (writer_ != nullptr) stats_.log_overflows = writer_->overflows();
  return stats_;
}

}  // namespace grindforce::runtime

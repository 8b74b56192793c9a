#include "grindforce/core/safety_supervisor.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace grindforce {
namespace {

// throws unless lo < value <= hi (or lo <= value when closed)
void require(bool ok, const char* field, double value, const char* range) {
  if (!ok)
    throw std::invalid_argument(std::string("safety.") + field + ": " + std::to_string(value) + " is not in " + range);
}

}  // namespace

void SafetyParams::validate() const {
  require(std::isfinite(ts) && ts > 0.0, "ts", ts, "(0, inf)");
  require(std::isfinite(force_limit) && force_limit > 0.0 && force_limit <= 200.0, "force_limit", force_limit,
          "(0, 200]");
  require(timeout_cycles >= 1, "timeout_cycles", timeout_cycles, "[1, inf)");
  require(robot_timeout_cycles >= 1, "robot_timeout_cycles", robot_timeout_cycles, "[1, inf)");
  require(hold_cycles >= 0, "hold_cycles", hold_cycles, "[0, inf)");
  require(std::isfinite(displacement_limit) && displacement_limit > 0.0, "displacement_limit", displacement_limit,
          "(0, inf)");
  require(std::isfinite(displacement_rate_limit) && displacement_rate_limit > 0.0, "displacement_rate_limit",
          displacement_rate_limit, "(0, inf)");
  require(std::isfinite(command_rate_limit) && command_rate_limit > 0.0, "command_rate_limit", command_rate_limit,
          "(0, inf)");
  require(std::isfinite(retract_distance) && retract_distance >= 0.0, "retract_distance", retract_distance, "[0, inf)");
  require(std::isfinite(contact_force) && contact_force > 0.0, "contact_force", contact_force, "(0, inf)");
  require(contact_loss_cycles >= 1, "contact_loss_cycles", contact_loss_cycles, "[1, inf)");
  require(std::isfinite(retract_speed) && retract_speed > 0.0, "retract_speed", retract_speed, "(0, inf)");
  require(deadline_miss_budget >= 1, "deadline_miss_budget", deadline_miss_budget, "[1, inf)");
}

std::string_view to_string(SafetyState s) noexcept {
  switch (s) {
    case SafetyState::active: return "active";
    case SafetyState::hold: return "hold";
    case SafetyState::retract: return "retract";
  }
  return "unknown";
}

std::string_view to_string(FaultCause c) noexcept {
  switch (c) {
    case FaultCause::none: return "none";
    case FaultCause::force_limit: return "force_limit";
    case FaultCause::non_finite: return "non_finite";
    case FaultCause::displacement_limit: return "displacement_limit";
    case FaultCause::displacement_rate_limit: return "displacement_rate_limit";
    case FaultCause::sensor_status: return "sensor_status";
    case FaultCause::controller_fault: return "controller_fault";
    case FaultCause::sensor_timeout: return "sensor_timeout";
    case FaultCause::sequence_gap: return "sequence_gap";
    case FaultCause::robot_timeout: return "robot_timeout";
    case FaultCause::robot_status: return "robot_status";
    case FaultCause::interrupted: return "interrupted";
    case FaultCause::deadline_overrun: return "deadline_overrun";
  }
  return "unknown";
}

void SafetySupervisor::configure(const SafetyParams& params) {
  params.validate();
  params_ = params;
  reset(0.0);
}

void SafetySupervisor::reset(double x0) noexcept {
  state_ = SafetyState::active;
  cause_ = FaultCause::none;
  fault_cycle_ = 0;
  cycle_ = 0;
  silent_cycles_ = 0;
  held_cycles_ = 0;
  command_ = std::isfinite(x0) ? x0 : 0.0;
  retract_target_ = command_;
  dx_prev_ = 0.0;
  have_dx_ = false;
  in_contact_ = false;
  contact_lost_ = false;
  below_contact_ = 0;
  contact_losses_ = 0;
  overrun_level_ = 0;
}

void SafetySupervisor::latch(FaultCause cause, SafetyState next) noexcept {
  cause_ = cause;
  fault_cycle_ = cycle_;
  state_ = next;
  held_cycles_ = 0;
  retract_target_ = command_ - params_.retract_distance;
}

void SafetySupervisor::interrupt() noexcept {
  // a new latch when active; a hold retracts now; a retract goes on
  if (state_ == SafetyState::active) {
    latch(FaultCause::interrupted, SafetyState::retract);
  } else if (state_ == SafetyState::hold) {
    state_ = SafetyState::retract;
    retract_target_ = command_ - params_.retract_distance;
  }
}

double SafetySupervisor::limited(double target) const noexcept {
  const double step = params_.command_rate_limit * params_.ts;
  return command_ + std::clamp(target - command_, -step, step);
}

double SafetySupervisor::step(const SafetyInput& in) noexcept {
  // checks, only while active: the first fault seen is the one latched
  if (state_ == SafetyState::active) {
    silent_cycles_ = in.fresh ? 0 : silent_cycles_ + 1;
    // the leaky count of missed deadlines: a miss adds one, an on-time cycle drains a tenth
    if (in.deadlines_missed > 0) overrun_level_ += in.deadlines_missed * kDeadlineMissDrainCycles;
    else if (overrun_level_ > 0)
      --overrun_level_;
    const bool finite = std::isfinite(in.f_measured) && std::isfinite(in.f_peak) && std::isfinite(in.dx) &&
                        std::isfinite(in.x_reference);
    const double dx_rate = have_dx_ ? (in.dx - dx_prev_) / params_.ts : 0.0;
    if (!finite) latch(FaultCause::non_finite, SafetyState::retract);
    else if (std::max(std::abs(in.f_measured), std::abs(in.f_peak)) > params_.force_limit)
      latch(FaultCause::force_limit, SafetyState::retract);
    else if (in.sensor_error)
      latch(FaultCause::sensor_status, SafetyState::retract);
    else if (in.controller_status != Status::ok)
      latch(FaultCause::controller_fault, SafetyState::retract);
    else if (std::abs(in.dx) > params_.displacement_limit)
      latch(FaultCause::displacement_limit, SafetyState::retract);
    else if (std::abs(dx_rate) > params_.displacement_rate_limit)
      latch(FaultCause::displacement_rate_limit, SafetyState::retract);
    else if (silent_cycles_ > static_cast<std::uint64_t>(params_.timeout_cycles))
      latch(FaultCause::sensor_timeout, SafetyState::hold);
    else if (in.fresh && in.sequence_gap > params_.max_sequence_gap)
      latch(FaultCause::sequence_gap, SafetyState::hold);
    else if (in.robot_silent_cycles > static_cast<std::uint64_t>(params_.robot_timeout_cycles))
      latch(FaultCause::robot_timeout, SafetyState::hold);
    else if (in.robot_error)
      latch(FaultCause::robot_status, SafetyState::hold);
    else if (overrun_level_ > static_cast<std::uint64_t>(params_.deadline_miss_budget) * kDeadlineMissDrainCycles)
      latch(FaultCause::deadline_overrun, SafetyState::hold);
    if (finite) {
      dx_prev_ = in.dx;
      have_dx_ = true;
    }
  }
  // contact: gained, kept, or lost while force is wanted (reported, not a fault)
  if (std::isfinite(in.f_measured)) {
    if (std::abs(in.f_measured) >= params_.contact_force) {
      in_contact_ = true;
      contact_lost_ = false;
      below_contact_ = 0;
    } else if (in_contact_ && in.f_desired > params_.contact_force &&
               ++below_contact_ > static_cast<std::uint64_t>(params_.contact_loss_cycles)) {
      in_contact_ = false;
      contact_lost_ = true;
      ++contact_losses_;
    }
  }
  // hold for its cycles, then retract
  if (state_ == SafetyState::hold && held_cycles_++ >= static_cast<std::uint64_t>(params_.hold_cycles)) {
    state_ = SafetyState::retract;
    retract_target_ = command_ - params_.retract_distance;
  }
  // the command: follow, hold or retract, never faster than the rate limits
  switch (state_) {
    case SafetyState::active: command_ = limited(in.x_reference + in.dx); break;
    case SafetyState::hold: break;
    case SafetyState::retract: {
      const double step = std::min(params_.retract_speed, params_.command_rate_limit) * params_.ts;
      command_ = std::max(retract_target_, command_ - step);
      break;
    }
  }
  ++cycle_;
  return command_;
}

}  // namespace grindforce

#pragma once
//! \file safety_supervisor.hpp
//! \brief The safety supervisor: checks every cycle's inputs and shapes the command to the robot.
//!
//! Positions are along the pressing axis, pressing-positive; retracting means decreasing x.
//! Safe states, reached from the cycle a condition is seen (cycle counts are of step() calls):
//! - force |f_m| above `force_limit` (at most 200 N, the sensor's range), or |f_peak| (the worst of
//!   the cycle's other sensor records) above it -> latched, retract at once;
//! - a non-finite input (force, displacement, reference) -> latched, retract at once from the last
//!   finite command;
//! - |dx| above `displacement_limit` or |d dx/dt| above `displacement_rate_limit` -> latched, retract;
//! - a sensor status error, or a controller step that faulted -> latched, retract;
//! - no fresh sensor sample for more than `timeout_cycles` cycles, or a sequence gap larger than
//!   `max_sequence_gap`, or no robot state for more than `robot_timeout_cycles` cycles, or a robot
//!   reporting an error -> latched, hold the last command for `hold_cycles` cycles (counting the
//!   latching one), then retract;
//! - deadlines missed beyond `deadline_miss_budget` (a leaky count: each missed deadline adds one,
//!   each cycle on time drains 1/`kDeadlineMissDrainCycles`, so bursts up to the budget pass and a
//!   sustained miss rate above 10 % does not) -> latched as `deadline_overrun`, hold, then retract.
//! interrupt() (an operator's stop: SIGINT, SIGTERM) retracts from any state: latched as
//! `interrupted` when nothing was, else the latched cause is kept; retracted() tells when the
//! command has reached its retract target.
//! Retracting moves the command away from the surface at `retract_speed` until it is
//! `retract_distance` behind where the fault was latched, then stays there. A latched fault keeps
//! its cause and cycle until reset(). The command never moves faster than `command_rate_limit`
//! and is never non-finite. Loss of contact (after contact, |f_m| below `contact_force` for more
//! than `contact_loss_cycles` while f_d is above it) is detected and counted, not latched: the
//! controller goes on pressing toward the surface.

#include <cstdint>
#include <string_view>

#include "grindforce/core/status.hpp"

namespace grindforce {

//! The supervisor's limits; validate() throws std::invalid_argument naming the field.
struct SafetyParams {
  double ts{0.001};                     //!< cycle time [s]; > 0
  double force_limit{50.0};             //!< largest allowed |f_m| [N]; 0 < limit <= 200
  int timeout_cycles{20};               //!< cycles without a fresh sample before the fault; >= 1
  int hold_cycles{50};                  //!< cycles the command is held before retracting; >= 0
  std::uint32_t max_sequence_gap{10};   //!< largest tolerated number of lost packets at once
  int robot_timeout_cycles{100};        //!< cycles without robot state before the fault; >= 1
  double displacement_limit{0.05};      //!< largest allowed |dx| [m]; > 0
  double displacement_rate_limit{0.1};  //!< largest allowed |d dx/dt| [m/s]; > 0
  double command_rate_limit{0.1};       //!< largest command speed [m/s]; > 0
  double retract_distance{0.01};        //!< how far to retract [m]; >= 0
  double retract_speed{0.02};           //!< retract speed [m/s]; > 0 (capped by command_rate_limit)
  double contact_force{0.5};            //!< force that counts as contact [N]; > 0
  int contact_loss_cycles{50};          //!< cycles below it, after contact, that are a loss; >= 1
  int deadline_miss_budget{50};         //!< missed deadlines tolerated in a burst (leaky count); >= 1

  //! Throws std::invalid_argument naming `safety.<field>`, its value and the allowed range.
  void validate() const;
};

//! What the supervisor is doing.
enum class SafetyState : std::uint8_t {
  active = 0,  //!< force control: the command follows x_r + dx, rate-limited
  hold,        //!< a fault is latched; the last command is held
  retract,     //!< a fault is latched; the command moves away from the surface
};

//! Why a fault was latched.
enum class FaultCause : std::uint8_t {
  none = 0,                 //!< no fault
  force_limit,              //!< |f_m| above the force limit
  non_finite,               //!< a non-finite input
  displacement_limit,       //!< |dx| above its limit
  displacement_rate_limit,  //!< |d dx/dt| above its limit
  sensor_status,            //!< the sensor reported an error
  controller_fault,         //!< the control step returned a fault
  sensor_timeout,           //!< no fresh sample for too long
  sequence_gap,             //!< too many packets lost at once
  robot_timeout,            //!< the robot stopped answering
  robot_status,             //!< the robot reported an error
  interrupted,              //!< an operator's stop (interrupt())
  deadline_overrun,         //!< the loop missed more deadlines than its budget
};

//! On-time cycles that drain one missed deadline from the supervisor's leaky count.
inline constexpr std::uint64_t kDeadlineMissDrainCycles = 10;

//! A short lowercase name for a state.
std::string_view to_string(SafetyState s) noexcept;
//! A short lowercase name for a fault cause.
std::string_view to_string(FaultCause c) noexcept;

//! One cycle's inputs to the supervisor.
struct SafetyInput {
  bool fresh{true};                      //!< a new sensor sample arrived this cycle
  std::uint32_t sequence_gap{0};         //!< packets lost just before this cycle's sample
  std::uint64_t robot_silent_cycles{0};  //!< cycles since the robot's last state
  bool sensor_error{false};              //!< the sensor's status word is nonzero
  bool robot_error{false};               //!< the robot's last state reported an error
  double f_measured{0.0};                //!< measured force [N] (the newest sample's, which the controller uses)
  double f_peak{0.0};                    //!< the largest |force| of every sample received this cycle [N]; 0 when none
  double f_desired{0.0};                 //!< desired force [N]
  double dx{0.0};                        //!< the controller's command offset [m]
  double x_reference{0.0};               //!< reference position [m]
  Status controller_status{Status::ok};  //!< what the control step returned
  std::uint32_t deadlines_missed{0};     //!< deadlines the loop missed just before this cycle
};

//! The supervisor; configure() may throw, reset() and step() never allocate or throw.
class SafetySupervisor {
 public:
  //! Validates and stores the limits, then resets at x0 = 0.
  void configure(const SafetyParams& params);
  //! Clears any latched fault and starts active with the command at `x0` [m] (must be finite).
  void reset(double x0) noexcept;
  //! One cycle: checks the inputs and returns the command x_c [m] to send, always finite.
  double step(const SafetyInput& in) noexcept;

  //! An operator's stop: retract now (rate-limited, as after a fault), from active or hold; latches
  //! FaultCause::interrupted unless a fault is already latched.
  void interrupt() noexcept;
  //! True when retracting and the command has reached the retract target.
  bool retracted() const noexcept { return state_ == SafetyState::retract && command_ <= retract_target_; }

  //! The current state.
  SafetyState state() const noexcept { return state_; }
  //! The latched cause, or FaultCause::none.
  FaultCause cause() const noexcept { return cause_; }
  //! The cycle (0-based count of step() calls since reset) when the fault was latched.
  std::uint64_t fault_cycle() const noexcept { return fault_cycle_; }
  //! Number of step() calls since reset.
  std::uint64_t cycles() const noexcept { return cycle_; }
  //! True while contact is lost (see the file's description).
  bool contact_lost() const noexcept { return contact_lost_; }
  //! Number of contact losses since reset.
  std::uint64_t contact_losses() const noexcept { return contact_losses_; }
  //! The last command [m].
  double command() const noexcept { return command_; }
  //! The limits.
  const SafetyParams& params() const noexcept { return params_; }

 private:
  // latches `cause` now, entering `next`
  void latch(FaultCause cause, SafetyState next) noexcept;
  // moves the command toward `target`, by at most the rate limit
  double limited(double target) const noexcept;

  SafetyParams params_{};
  SafetyState state_{SafetyState::active};
  FaultCause cause_{FaultCause::none};
  std::uint64_t fault_cycle_{0};
  std::uint64_t cycle_{0};
  std::uint64_t silent_cycles_{0};
  std::uint64_t held_cycles_{0};
  double command_{0.0};
  double retract_target_{0.0};
  double dx_prev_{0.0};
  bool have_dx_{false};
  bool in_contact_{false};
  bool contact_lost_{false};
  std::uint64_t below_contact_{0};
  std::uint64_t contact_losses_{0};
  std::uint64_t overrun_level_{0};  // missed deadlines, in 1/kDeadlineMissDrainCycles
};

}  // namespace grindforce

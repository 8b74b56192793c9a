#pragma once
//! \file loop.hpp
//! \brief The 1 kHz runtime (`grindforce run`): the force controller against a sensor and a robot.
//!
//! A periodic loop on absolute CLOCK_MONOTONIC deadlines (`clock_nanosleep`, TIMER_ABSTIME). Each
//! cycle: poll the sensor link (newest wrench) and the robot link (newest state), take the pressing
//! force from the wrench (`sensor.pressing_sign` times Fz, after removing the tool's weight and the
//! zero drift with a GravityCompensator when a calibration is configured, at the sensor orientation
//! the robot last reported), step the impedance controller, pass everything through the
//! SafetySupervisor, send the command (along the force axis, or the pose a PoseReference gives for
//! it; the path's time stops while the supervisor holds or retracts, so a pose command never feeds
//! on after a fault, and a non-finite pose is never sent: the last good one is), and log the cycle
//! to the TraceWriter. A cycle allocates nothing, takes no lock and does no
//! blocking I/O. A compensation that cannot run (no pose from the robot yet, a bad quaternion) is a
//! controller fault for the supervisor, like a non-finite sample.

#include <Eigen/Geometry>
#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "grindforce/core/gravity_compensation.hpp"
#include "grindforce/core/impedance_controller.hpp"
#include "grindforce/core/safety_supervisor.hpp"
#include "grindforce/runtime/clock.hpp"
#include "grindforce/runtime/config.hpp"
#include "grindforce/runtime/robot_link.hpp"
#include "grindforce/runtime/sensor_link.hpp"
#include "grindforce/runtime/trace_writer.hpp"
#include "grindforce/sim/scenario.hpp"

namespace grindforce::runtime {

//! Percentiles of a set of durations [ns].
struct TimingSummary {
  std::int64_t p50{0};   //!< median
  std::int64_t p99{0};   //!< 99th percentile
  std::int64_t p999{0};  //!< 99.9th percentile
  std::int64_t max{0};   //!< largest
  std::uint64_t count{0};  //!< how many
};

//! Sorts `values` and summarises them (nearest-rank percentiles).
TimingSummary summarise(std::vector<std::int64_t>& values);

//! End-of-run statistics of `run`.
struct RunStats {
  TimingSummary period{};    //!< cycle start to cycle start
  TimingSummary latency{};   //!< the robot link's latency (grindforce: command to echo; kuka-rsi: message to answer)
  std::uint64_t cycles{0};           //!< cycles run
  std::uint64_t deadline_misses{0};  //!< cycles that ended after the next deadline
  LinkCounters sensor_packets{};     //!< the sensor link's packet counts
  LinkCounters robot_packets{};      //!< the robot link's packet counts
  std::uint64_t stale_cycles{0};       //!< cycles without a fresh wrench
  std::uint64_t log_overflows{0};      //!< cycle records the ring had no room for
  std::uint32_t robot_late_answers{0};  //!< kuka-rsi: the robot's last `Delay` count
  bool realtime_scheduling{false};     //!< SCHED_FIFO was granted
  bool memory_locked{false};           //!< mlockall succeeded
  SafetyState final_state{SafetyState::active};  //!< supervisor state at the end
  FaultCause fault{FaultCause::none};            //!< latched cause, if any
  std::uint64_t fault_cycle{0};                  //!< when it was latched
  std::uint64_t contact_losses{0};               //!< contact losses the supervisor detected
  double f_measured_final_mean{0.0};  //!< mean measured force over the last 0.5 s [N]
};

//! The statistics as a JSON object.
std::string stats_json(const RunStats& s);
//! The statistics as a few human-readable lines.
std::string stats_text(const RunStats& s);

//! Result of asking for real-time scheduling.
struct RealtimeResult {
  bool scheduling{false};  //!< SCHED_FIFO granted
  bool memory_locked{false};  //!< mlockall succeeded
  std::string warning;     //!< what was not permitted, empty when all was
};

//! Tries SCHED_FIFO at `priority` for the calling thread and mlockall(MCL_CURRENT | MCL_FUTURE).
RealtimeResult enable_realtime(int priority) noexcept;

//! The TCP pose that a command along the force axis means at time t (CommandMode::pose).
class PoseReference {
 public:
  //! Releases the reference.
  virtual ~PoseReference() = default;
  //! The pose for `x_command` [m] at `t` [s]; real-time safe.
  virtual void pose(double t, double x_command, Eigen::Vector3d& position, Eigen::Quaterniond& orientation) const noexcept = 0;
};

//! The scenario's path as TCP poses (the arm's workpiece, the tool axis along the surface normal);
//! throws std::invalid_argument for a 1-D scenario, which has no pose, or a build without MuJoCo.
std::unique_ptr<PoseReference> make_pose_reference(const sim::Scenario& scenario);

//! The controller side of the loop.
class RuntimeLoop {
 public:
  //! Configures controller, supervisor and compensation from the config and the scenario, takes the
  //! links (and, for CommandMode::pose, the pose reference) and preallocates the statistics for
  //! `duration`. Throws std::invalid_argument on bad parameters or a missing pose reference.
  RuntimeLoop(const RuntimeConfig& config, const sim::Scenario& scenario, std::unique_ptr<SensorLink> sensor,
              std::unique_ptr<RobotLink> robot, std::unique_ptr<PoseReference> pose = nullptr);
  //! Logs every cycle to `writer` (which must outlive the loop), or nothing when null.
  void set_writer(TraceWriter* writer) noexcept { writer_ = writer; }
  //! Start-up, not real-time: starts the sensor, then every millisecond polls both links and
  //! commands the start position, until a wrench and a robot report (with a pose, when the
  //! compensation needs one) have arrived, or the startup timeout. Returns what is missing, empty
  //! when ready; the counts start afresh after it.
  std::string wait_for_hardware();
  //! One cycle started at `now_ns`; real-time safe.
  void cycle(std::int64_t now_ns) noexcept;
  //! Runs `duration` of cycles on absolute deadlines (after wait_for_hardware()), stops the sensor,
  //! then summarises.
  RunStats run(const std::atomic<bool>* stop = nullptr);
  //! The supervisor (for inspection).
  const SafetySupervisor& supervisor() const noexcept { return supervisor_; }
  //! Statistics so far (timing summaries are filled by run()).
  const RunStats& stats() const noexcept { return stats_; }
  //! The start position along the force axis [m] (the scenario's -gap).
  double x_reference() const noexcept { return x_reference_; }
  //! The pressing force the last cycle ran on [N] (NaN when it could not be had).
  double f_measured() const noexcept { return f_measured_; }
  //! The command the last cycle sent, along the force axis [m].
  double x_command() const noexcept { return x_command_; }

 private:
  // the pressing force from the newest wrench; a status other than ok when it cannot be had
  Status pressing_force(double& f) const noexcept;
  // sends the command for x_command at path time t; returns the robot link's send latency or -1
  std::int64_t command(double t, double x_command) noexcept;

  RuntimeConfig config_;
  sim::ForceProfile force_{};
  double ts_{0.001};
  double x_reference_{0.0};
  ImpedanceController controller_{};
  SafetySupervisor supervisor_{};
  std::optional<GravityCompensator> compensator_{};
  std::unique_ptr<SensorLink> sensor_;
  std::unique_ptr<RobotLink> robot_;
  std::unique_ptr<PoseReference> pose_;
  TraceWriter* writer_{nullptr};
  RunStats stats_{};
  std::vector<std::int64_t> periods_;
  std::vector<std::int64_t> latencies_;
  std::vector<double> forces_;
  std::uint64_t cycle_{0};
  std::int64_t last_start_ns_{0};
  std::uint64_t robot_silent_{0};
  WrenchSample wrench_{};
  RobotFeedback feedback_{};
  bool have_pose_{false};
  double f_measured_{0.0};
  double x_command_{0.0};
  double path_t_{0.0};
  RobotCommand last_pose_{};
};

}  // namespace grindforce::runtime

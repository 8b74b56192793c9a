#pragma once
//! \file loop.hpp
//! \brief The 1 kHz runtime (`grindforce run`): the force controller against a sensor and a robot.
//!
//! A periodic loop on absolute CLOCK_MONOTONIC deadlines (`clock_nanosleep`, TIMER_ABSTIME). Each
//! cycle: poll the sensor link (newest wrench) and the robot link (newest state), take the pressing
//! force from the wrench (`sensor.pressing_sign` times Fz, after removing the tool's weight and the
//! zero drift with a GravityCompensator when a calibration is configured, at the sensor orientation
//! the robot last reported), step the impedance controller, pass everything through the
//! SafetySupervisor (which sees every record of the cycle: the largest force and any error status,
//! while the controller uses the newest), send the command (along the force axis, or the pose a PoseReference gives for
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
#include "grindforce/runtime/motion_source.hpp"
#include "grindforce/runtime/pose_reference.hpp"
#include "grindforce/runtime/robot_link.hpp"
#include "grindforce/runtime/run_stats.hpp"
#include "grindforce/runtime/runtime_params.hpp"
#include "grindforce/runtime/sensor_link.hpp"
#include "grindforce/runtime/trace_writer.hpp"

namespace grindforce::runtime {

//! The controller side of the loop.
class RuntimeLoop {
 public:
  //! Configures controller, supervisor and compensation from the config and the parameters, takes
  //! the links (and, for CommandMode::pose, the pose reference) and preallocates the statistics
  //! (fixed-size, whatever the duration). Throws std::invalid_argument on bad parameters, on what
  //! check_run() refuses, or on a missing pose reference.
  RuntimeLoop(const RuntimeConfig& config, const RuntimeParams& params, std::unique_ptr<SensorLink> sensor,
              std::unique_ptr<RobotLink> robot, std::unique_ptr<PoseReference> pose = nullptr);
  //! Logs every cycle to `writer` (which must outlive the loop), or nothing when null.
  void set_writer(TraceWriter* writer) noexcept { writer_ = writer; }
  //! Commands from `source` (which must outlive the loop) instead of the force law: each cycle its
  //! command is the reference plus the offset the supervisor checks (f_desired is 0, so no contact
  //! loss is counted), its phase is logged, and run() ends after the cycle it says it is done;
  //! null: the force law (the default).
  void set_motion_source(MotionSource* source) noexcept { source_ = source; }
  //! True when the motion source said it is done.
  bool source_done() const noexcept { return source_done_; }
  //! Start-up, not real-time: starts the sensor, then every millisecond polls both links. Nothing
  //! is commanded until the robot has reported where it is (refused when that is farther than
  //! `safety.start_move_limit` from the start) and a wrench has arrived; then the command moves
  //! from the reported position to the start at the retract speed (capped by the command rate
  //! limit), stopping should the force exceed `safety.force_limit`. Ready when the command is at
  //! the start and the robot has reported (with a pose, when the compensation needs one); ends
  //! early on the startup timeout or `stop` (at once). Returns what is missing or went wrong, with
  //! how many datagrams came from where, empty when ready; the counts start afresh after it.
  //! With `sensor.tare_ms`, the robot held at the start that long, the mean pressing force is
  //! taken as the sensor's bias and removed from every reading after (RunStats::tare_bias);
  //! refused when it is more than `safety.contact_force` off zero, or its samples that far apart.
  std::string wait_for_hardware(const std::atomic<bool>* stop = nullptr);
  //! One cycle started at `now_ns`; real-time safe.
  void cycle(std::int64_t now_ns) noexcept;
  //! Runs `duration` of cycles on absolute deadlines (after wait_for_hardware()), stops the sensor,
  //! then summarises. When `stop` is set the supervisor is interrupted: the loop goes on cycling
  //! while it retracts (rate-limited, as after a fault) and ends when the retract is done (or its
  //! time and 0.5 s have passed), with RunStats::interrupted.
  RunStats run(const std::atomic<bool>* stop = nullptr);
  //! The supervisor (for inspection).
  const SafetySupervisor& supervisor() const noexcept { return supervisor_; }
  //! Statistics so far (timing summaries are filled by run()).
  const RunStats& stats() const noexcept { return stats_; }
  //! The start position along the force axis [m] (RuntimeParams::x_start).
  double x_reference() const noexcept { return x_reference_; }
  //! The pressing force the last cycle ran on [N] (NaN when it could not be had).
  double f_measured() const noexcept { return f_measured_; }
  //! The command the last cycle sent, along the force axis [m].
  double x_command() const noexcept { return x_command_; }

 private:
  // the start's tare (sensor.tare_ms): the mean pressing force held at x_start, into `bias` [N]
  // over `samples`; empty when taken, else why not
  std::string tare(const std::atomic<bool>* stop, std::uint64_t& samples, double& bias);
  // the pressing force of `sample`, less the tare's bias; a status other than ok when it cannot be had
  Status pressing_force(const WrenchSample& sample, double& f) const noexcept;
  // sends the command for x_command at path time t; returns the robot link's send latency or -1
  std::int64_t command(double t, double x_command) noexcept;

  RuntimeConfig config_;
  ForceProfile force_{};
  double ts_{0.001};
  double x_reference_{0.0};
  double bias_{0.0};
  ImpedanceController controller_{};
  SafetySupervisor supervisor_{};
  std::optional<GravityCompensator> compensator_{};
  std::unique_ptr<SensorLink> sensor_;
  std::unique_ptr<RobotLink> robot_;
  std::unique_ptr<PoseReference> pose_;
  TraceWriter* writer_{nullptr};
  MotionSource* source_{nullptr};
  bool source_done_{false};
  RunStats stats_{};
  std::unique_ptr<TimingHistogram> periods_;
  std::unique_ptr<TimingHistogram> latencies_;
  std::unique_ptr<TimingHistogram> wakeups_;
  std::uint32_t missed_{0};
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
  std::int64_t last_valid_ns_{0};
  bool interrupted_{false};
};

}  // namespace grindforce::runtime

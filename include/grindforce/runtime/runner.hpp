#pragma once
//! \file runner.hpp
//! \brief A cell run in one call: the loop's thread (pinned, SCHED_FIFO when permitted), the start-up,
//! the stop (a flag of the caller's, or SIGINT/SIGTERM when asked for) with its retract, and the trace.
//!
//! Exceptions only at setup (the constructor); run() returns what happened as a RunResult.

#include <signal.h>

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "grindforce/runtime/config.hpp"
#include "grindforce/runtime/loop.hpp"
#include "grindforce/runtime/pose_reference.hpp"
#include "grindforce/runtime/robot_link.hpp"
#include "grindforce/runtime/run_stats.hpp"
#include "grindforce/runtime/runtime_params.hpp"
#include "grindforce/runtime/sensor_link.hpp"
#include "grindforce/runtime/trace_writer.hpp"

namespace grindforce::runtime {

//! What ends a run early (the loop then retracts, as after a fault, and stops).
enum class StopOn : std::uint8_t {
  flag,     //!< RunOptions::stop_flag alone (nothing when it is null); no signal handler is touched
  signals,  //!< SIGINT and SIGTERM, caught while the runner lives; the previous handlers are restored after
};

//! How a run ended.
enum class RunOutcome : std::uint8_t {
  completed,           //!< the loop ran its duration (RunStats::fault says whether the supervisor latched one)
  interrupted,         //!< stopped during the loop: retracted, then stopped (RunStats::interrupted)
  stopped_at_startup,  //!< stopped while waiting for the hardware: nothing was commanded but the start-up move
  startup_failed,      //!< the start-up refused, timed out, or real-time was required and refused (see failure)
};

//! A short lowercase name ("completed", "interrupted", "stopped-at-startup", "startup-failed").
std::string_view to_string(RunOutcome outcome) noexcept;

//! How the runner runs a cell.
struct RunOptions {
  StopOn stop_on{StopOn::flag};                 //!< what stops the run early
  const std::atomic<bool>* stop_flag{nullptr};  //!< StopOn::flag: set it (from any thread) to retract and stop
  std::string trace_path;                       //!< the per-cycle CSV (trace_writer.hpp); empty: none written
  //! Called with each warning (a thread left unpinned, real-time not permitted), from the caller's
  //! thread in the constructor or from the loop's thread before its first cycle, never during the
  //! loop; empty: the warnings are only returned (RunResult::warnings). The library prints nothing.
  std::function<void(const std::string&)> on_warning;
  //! Commands from this source instead of the force law (RuntimeLoop::set_motion_source; it must
  //! outlive the runner); the run ends when it is done, or at the config's duration
  MotionSource* motion{nullptr};
  //! The trace's `phase` column: the name of each of the motion source's phases; empty: no column
  std::vector<std::string> phase_names;
};

//! The links and the pose reference, when the integrator makes them (sockets bound already, a link
//! of its own); a link left null is made from the config (make_sensor_link, make_robot_link).
struct CellLinks {
  std::unique_ptr<SensorLink> sensor;   //!< the force sensor
  std::unique_ptr<RobotLink> robot;     //!< the robot
  std::unique_ptr<PoseReference> pose;  //!< the path as poses; needed for CommandMode::pose
};

//! What a run returns.
struct RunResult {
  RunOutcome outcome{RunOutcome::completed};  //!< how it ended
  //! completed, interrupted: the run's statistics, with the trace's overflows and write error;
  //! otherwise only the real-time flags
  RunStats stats{};
  std::string failure;                //!< startup_failed: what was missing or refused, empty otherwise
  int signal{0};                      //!< StopOn::signals: the signal that stopped the run; 0 when none did
  std::vector<std::string> warnings;  //!< every warning of the runner, in order
  //! True when a stop ended the run (in the loop or at start-up).
  bool stopped() const noexcept {
    return outcome == RunOutcome::interrupted || outcome == RunOutcome::stopped_at_startup;
  }
};

//! Runs one cell: as libfranka's Robot::control, the runner owns the loop. Not copyable or movable;
//! at most one runner with StopOn::signals lives at a time.
class CellRunner {
 public:
  //! Builds the loop (binding the links the config names, unless `links` holds them), opens the trace
  //! and pins its writer (`realtime.writer_cpu`), then, with StopOn::signals, installs the handlers.
  //! Throws std::invalid_argument on what RuntimeLoop refuses or on options that contradict each
  //! other, std::logic_error when another runner already catches the signals, std::runtime_error on
  //! a bind or trace file failure.
  CellRunner(const RuntimeConfig& config, const RuntimeParams& params, RunOptions options = {}, CellLinks links = {});
  //! Restores the signal handlers it replaced; closes the trace.
  ~CellRunner();
  //! Not copyable.
  CellRunner(const CellRunner&) = delete;
  //! Not assignable.
  CellRunner& operator=(const CellRunner&) = delete;
  //! Once: on a thread of its own (`realtime.cpu`, SCHED_FIFO at `realtime.priority` and locked memory
  //! when `realtime.enabled` and permitted), waits for the hardware, then runs the loop for the
  //! config's duration or until the stop, retracting on it; closes the trace. Never throws but
  //! std::logic_error when called a second time.
  RunResult run();
  //! The loop (for inspection after run()).
  const RuntimeLoop& loop() const noexcept { return *loop_; }

 private:
  // records a warning and passes it on
  void warn(std::string text);

  RuntimeConfig config_;
  RunOptions options_;
  std::unique_ptr<RuntimeLoop> loop_;
  std::unique_ptr<TraceWriter> writer_;
  std::vector<std::string> warnings_;
  bool ran_{false};
  bool signals_installed_{false};
  struct sigaction previous_int_ {};
  struct sigaction previous_term_ {};
};

//! A CellRunner built and run in one call; throws as its constructor does.
RunResult run_cell(const RuntimeConfig& config, const RuntimeParams& params, RunOptions options = {},
                   CellLinks links = {});

}  // namespace grindforce::runtime

#pragma once
//! \file loop.hpp
//! \brief The 1 kHz runtime (`grindforce run`) and the simulated hardware (`grindforce sim-server`).
//!
//! Both run a periodic loop on absolute CLOCK_MONOTONIC deadlines (`clock_nanosleep`,
//! TIMER_ABSTIME). The controller's cycle: drain the socket (wrench and robot-state records from the
//! configured server only; others are dropped and counted), step the impedance controller on the
//! newest force, pass everything through the SafetySupervisor, send the command, log the cycle to
//! the TraceWriter. A cycle allocates nothing, takes no lock and does no blocking I/O.
//! The server's cycle: apply the newest command to the scenario's 1-D robot, compute contact and
//! sensor, stream the wrench, and answer every command with the robot's state.

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "grindforce/core/impedance_controller.hpp"
#include "grindforce/core/safety_supervisor.hpp"
#include "grindforce/runtime/protocol.hpp"
#include "grindforce/runtime/trace_writer.hpp"
#include "grindforce/runtime/udp.hpp"
#include "grindforce/sim/environment.hpp"
#include "grindforce/sim/force_sensor.hpp"
#include "grindforce/sim/robot_model.hpp"
#include "grindforce/sim/scenario.hpp"

namespace grindforce::runtime {

//! The YAML config both commands read (see docs/runtime.md).
struct RuntimeConfig {
  std::string scenario{"paper-6.1-flat"};  //!< built-in scenario or YAML file: f_d, plant, ts
  std::string controller{"dpavic"};        //!< the scenario's controller to run
  double duration{2.0};                    //!< how long `run` controls [s]; > 0
  Endpoint controller_endpoint{"127.0.0.1", 49200};  //!< where `run` binds (`network.controller`)
  Endpoint server_endpoint{"127.0.0.1", 49201};      //!< where `sim-server` binds (`network.server`)
  bool realtime{true};           //!< try SCHED_FIFO and mlockall (`realtime.enabled`)
  bool require_realtime{false};  //!< fail instead of warning when not permitted (`realtime.require`)
  int priority{80};              //!< SCHED_FIFO priority (`realtime.priority`), 1..99
  double startup_timeout{5.0};   //!< how long `run` waits for the first wrench [s]
  double server_idle_timeout{1.0};  //!< `sim-server` stops this long after the last command [s]
  double server_max_duration{600.0};  //!< `sim-server` stops after this long in any case [s]
  SafetyParams safety{};         //!< the supervisor's limits (`safety.*`); ts and cycles come from the scenario
  double sensor_timeout_ms{20.0};  //!< silence before the fault (`safety.sensor_timeout_ms`) [ms]
  double hold_ms{50.0};            //!< hold before retracting (`safety.hold_ms`) [ms]
  double robot_timeout_ms{100.0};  //!< robot silence before the fault (`safety.robot_timeout_ms`) [ms]
  std::string output{"out/run"};  //!< directory of trace.csv and stats.json
};

//! Loads the config from a YAML file; unknown keys and bad values throw std::invalid_argument
//! naming the file and key.
RuntimeConfig load_runtime_config(const std::string& path);
//! Parses the config from YAML text (`source` names it in errors).
RuntimeConfig parse_runtime_config(const std::string& yaml, const std::string& source);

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
  TimingSummary latency{};   //!< command sent to its state echo received
  std::uint64_t cycles{0};           //!< cycles run
  std::uint64_t deadline_misses{0};  //!< cycles that ended after the next deadline
  std::uint64_t packets_received{0};  //!< wrench records accepted
  std::uint64_t packets_lost{0};      //!< gaps in the wrench sequence
  std::uint64_t packets_late{0};      //!< wrench records older than one already used (reordered, duplicated)
  std::uint64_t packets_malformed{0};  //!< datagrams any decoder rejected
  std::uint64_t packets_foreign{0};    //!< datagrams from a source other than the server
  std::uint64_t stale_cycles{0};       //!< cycles without a fresh wrench
  std::uint64_t log_overflows{0};      //!< cycle records the ring had no room for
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

//! The monotonic clock [ns].
std::int64_t monotonic_ns() noexcept;

//! The controller side of the loop.
class RuntimeLoop {
 public:
  //! Configures controller and supervisor from the scenario, takes the socket and the server's
  //! address, and preallocates the statistics for `duration`. Throws on bad parameters.
  RuntimeLoop(const RuntimeConfig& config, const sim::Scenario& scenario, UdpSocket socket, const sockaddr_in& server);
  //! Logs every cycle to `writer` (which must outlive the loop), or nothing when null.
  void set_writer(TraceWriter* writer) noexcept { writer_ = writer; }
  //! Waits (not real-time) up to the startup timeout for the first wrench; false on timeout.
  bool wait_for_sensor();
  //! One cycle started at `now_ns`; real-time safe.
  void cycle(std::int64_t now_ns) noexcept;
  //! Runs `duration` of cycles on absolute deadlines (after wait_for_sensor()), then summarises.
  RunStats run(const std::atomic<bool>* stop = nullptr);
  //! The supervisor (for inspection).
  const SafetySupervisor& supervisor() const noexcept { return supervisor_; }
  //! Statistics so far (timing summaries are filled by run()).
  const RunStats& stats() const noexcept { return stats_; }

 private:
  // takes every waiting datagram; true when a fresh wrench arrived
  bool drain() noexcept;

  RuntimeConfig config_;
  sim::ForceProfile force_{};
  double ts_{0.001};
  double x_reference_{0.0};
  ImpedanceController controller_{};
  SafetySupervisor supervisor_{};
  UdpSocket socket_;
  sockaddr_in server_{};
  TraceWriter* writer_{nullptr};
  RunStats stats_{};
  std::vector<std::int64_t> periods_;
  std::vector<std::int64_t> latencies_;
  std::vector<double> forces_;
  std::uint64_t cycle_{0};
  std::int64_t start_ns_{0};
  std::int64_t last_start_ns_{0};
  std::int64_t last_latency_ns_{-1};
  std::uint32_t command_sequence_{0};
  bool have_wrench_{false};
  std::uint32_t last_sequence_{0};
  std::uint32_t gap_{0};
  std::uint64_t robot_silent_{0};
  bool state_seen_{false};
  WrenchPacket wrench_{};
};

//! The simulated hardware: the scenario's 1-D robot, contact and sensor behind the protocols.
class SimServer {
 public:
  //! Configures the plant from the scenario, takes the socket and the controller's address.
  SimServer(const RuntimeConfig& config, const sim::Scenario& scenario, UdpSocket socket, const sockaddr_in& controller);
  //! One cycle started at `now_ns`; real-time safe.
  void cycle(std::int64_t now_ns) noexcept;
  //! Runs until `stop`, the idle timeout after the last command, or the maximum duration.
  void run(const std::atomic<bool>* stop = nullptr);
  //! Commands applied.
  std::uint64_t commands() const noexcept { return commands_; }
  //! Datagrams dropped: from other sources, or malformed.
  std::uint64_t dropped() const noexcept { return dropped_; }

 private:
  RuntimeConfig config_;
  double ts_{0.001};
  std::uint64_t seed_{1};
  sim::RobotModel robot_{};
  sim::Environment environment_{};
  sim::ForceSensor sensor_{};
  UdpSocket socket_;
  sockaddr_in controller_{};
  double x_{0.0};
  double x_command_{0.0};
  std::uint64_t k_{0};
  std::uint32_t sequence_{0};
  std::uint32_t state_sequence_{0};
  std::uint64_t commands_{0};
  std::uint64_t dropped_{0};
  bool have_command_{false};
  std::uint32_t last_command_sequence_{0};
  std::int64_t last_command_ns_{0};
};

}  // namespace grindforce::runtime

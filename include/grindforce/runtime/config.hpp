#pragma once
//! \file config.hpp
//! \brief The YAML config `grindforce run` and `grindforce sim-server` both read (docs/runtime.md).
//!
//! One file describes both ends of the loop: the sensor link and the robot link each name the
//! controller's own endpoint (`local`, where `run` binds) and the hardware's (`remote`, where the
//! sensor or robot is, and where `sim-server` binds to play it). Everything binds to loopback
//! unless an address is named.

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "grindforce/core/safety_supervisor.hpp"
#include "grindforce/runtime/protocol_settings.hpp"
#include "grindforce/runtime/runtime_params.hpp"
#include "grindforce/runtime/udp.hpp"

namespace grindforce::io {
class KeyReader;
}  // namespace grindforce::io

namespace grindforce::runtime {

//! The wire protocol of the force sensor.
enum class SensorProtocol : std::uint8_t {
  grindforce,  //!< the grindforce wrench stream (protocols/grindforce/), pushed by the sensor
  ati_rdt,     //!< ATI Net F/T RDT (protocols/ati_rdt/): a start request, then 36-byte records in counts
};

//! The wire protocol of the robot.
enum class RobotProtocol : std::uint8_t {
  grindforce,  //!< grindforce position commands and robot-state records (protocols/grindforce/)
  kuka_rsi,    //!< KUKA RSI XML (protocols/kuka_rsi/): the robot sends first, the controller answers with a correction
};

//! What the controller commands.
enum class CommandMode : std::uint8_t {
  axis,  //!< the position along the force axis (the 1-D coordinate, pressing-positive)
  pose,  //!< the full TCP pose on the scenario's path (grindforce protocol, arm scenarios only)
};

//! A short lowercase name ("grindforce", "ati-rdt").
std::string_view to_string(SensorProtocol p) noexcept;
//! A short lowercase name ("grindforce", "kuka-rsi").
std::string_view to_string(RobotProtocol p) noexcept;
//! A short lowercase name ("axis", "pose").
std::string_view to_string(CommandMode m) noexcept;

//! The force sensor's link (`sensor.*`).
struct SensorLinkConfig {
  SensorProtocol protocol{SensorProtocol::grindforce};  //!< `sensor.protocol`: grindforce | ati-rdt
  Endpoint local{"127.0.0.1", 49200};                   //!< where `run` receives the wrench
  Endpoint remote{"127.0.0.1", 49201};                  //!< the sensor (ATI's RDT port is 49152); only it may send
  double pressing_sign{-1.0};  //!< the pressing force is pressing_sign * Fz of the sensor's frame; -1 or +1
  //! `sensor.tare_ms`: at the start of each run, in free space at x_start, the pressing force's
  //! mean over this long is taken as the sensor's bias and removed from every reading [ms],
  //! 0..5000; 0: no tare (yesterday's zero stands)
  double tare_ms{0.0};
  //! the protocols' own blocks of `sensor.*` keys, each read by its row (protocols/<name>/config.hpp)
  ProtocolSettingsSet settings{};
};

//! The robot's link (`robot.*`).
struct RobotLinkConfig {
  RobotProtocol protocol{RobotProtocol::grindforce};  //!< `robot.protocol`: grindforce | kuka-rsi
  CommandMode command{CommandMode::axis};             //!< `robot.command`: axis | pose
  Endpoint local{"127.0.0.1", 49202};                 //!< where `run` receives the robot's state
  Endpoint remote{"127.0.0.1", 49203};                //!< the robot; only it may send (kuka-rsi: its address, any port)
  //! the protocols' own blocks of `robot.*` keys, each read by its row (protocols/<name>/config.hpp)
  ProtocolSettingsSet settings{};
};

//! The simulated hardware's own settings (`sim_server.*`).
struct SimServerConfig {
  double idle_timeout{1.0};     //!< stop this long after the last command [s]
  double max_duration{600.0};   //!< stop after this long in any case [s]
  std::string calibration_out;  //!< when set, the arm's sensor calibration is written here (YAML) at start
  //! the simulated protocols' own blocks of `sim_server.*` keys, each read by its row
  ProtocolSettingsSet settings{};
};

//! The identification experiment's bounds (`identify.*`, read by `grindforce identify`): every
//! motion within `travel_limit` of the start, and the supervisor's force limit its own.
struct IdentifyConfig {
  double travel_limit{0.025};    //!< farthest any command goes from x_start, either way [m]; 0.001..0.5
  double amplitude{5e-4};        //!< free-space step and largest excitation in contact [m]; 1e-6..5e-3
  double approach_speed{0.005};  //!< speed of the guarded approach and the press [m/s]; 1e-5..0.1
  double contact_force{1.0};     //!< force over the rest level the press holds in contact [N]; > 0
  //! the supervisor's force limit during the experiment [N]; 0: 3 f_d (control.force.desired)
  double force_limit{0.0};
  double rest_time{0.5};     //!< the sensor at rest [s]; 0.05..60
  double free_time{2.0};     //!< free-space excitation [s]; 0.1..600
  double contact_time{3.0};  //!< excitation in contact [s]; 0.1..600
};

//! Everything `run` and `sim-server` read.
struct RuntimeConfig {
  std::string scenario{"paper-6.1-flat"};  //!< built-in scenario or YAML file: f_d, plant, ts
  std::string controller{"dpavic"};        //!< the scenario's controller to run
  //! `control.*`: the law, force and start given in the config itself; when set, `run` reads no
  //! scenario (a real cell); `sim-server` still plays `scenario`'s plant
  std::optional<RuntimeParams> control{};
  double duration{2.0};          //!< how long `run` controls [s]; > 0
  SensorLinkConfig sensor{};     //!< the force sensor
  RobotLinkConfig robot{};       //!< the robot
  std::string calibration;       //!< `gravity.calibration`: a `grindforce calibrate` YAML; empty: no compensation
  bool realtime{true};           //!< try SCHED_FIFO and mlockall (`realtime.enabled`)
  bool require_realtime{false};  //!< fail instead of warning when not permitted (`realtime.require`)
  int priority{80};              //!< SCHED_FIFO priority (`realtime.priority`), 1..99
  //! `realtime.spin_us`: with `realtime.enabled`, sleep until this long before each deadline, then
  //! spin to it [us], 0..900 (0: sleep to the deadline); 250 cut the period's p99 here (docs/runtime.md)
  double spin_us{250.0};
  int cpu{-1};                     //!< `realtime.cpu`: pin the loop's thread to this CPU; -1 none
  int writer_cpu{-1};              //!< `realtime.writer_cpu`: pin the trace writer's thread to this CPU; -1 none
  double startup_timeout{5.0};     //!< how long `run` waits for the first wrench [s]
  SimServerConfig server{};        //!< the simulated hardware (`sim_server.*`)
  SafetyParams safety{};           //!< the supervisor's limits (`safety.*`); ts and cycles come from the scenario
  double sensor_timeout_ms{20.0};  //!< silence before the fault (`safety.sensor_timeout_ms`) [ms]
  double hold_ms{50.0};            //!< hold before retracting (`safety.hold_ms`) [ms]
  double robot_timeout_ms{100.0};  //!< robot silence before the fault (`safety.robot_timeout_ms`) [ms]
  //! `safety.start_tolerance`: how far past the surface (x > 0) a start may lie [m], 0..0.005
  double start_tolerance{0.0005};
  //! `safety.start_move_limit`: the farthest the robot may be from the start when it first reports
  //! (the start-up moves it there at the retract speed) [m], 0..0.1
  double start_move_limit{0.02};
  std::string output{"out/run"};  //!< directory of trace.csv and stats.json
  IdentifyConfig identify{};      //!< the identification experiment's bounds (`identify.*`)
};

//! The shortest loop period `run` accepts [s]: a shorter one cannot be held on a general-purpose
//! kernel (1e-5 s missed 83-95 % of its deadlines here); the supervisor's deadline-miss budget
//! faults a period that is accepted but still not held.
inline constexpr double kMinLoopPeriod = 2.5e-4;

//! Checks what runs against the limits it runs under, before anything moves: the start no more
//! than `start_tolerance` past the surface, the desired force (and its step) below
//! `safety.force_limit`, the period at least kMinLoopPeriod. Throws std::invalid_argument naming
//! `prefix.<field>`, its value and the limit (with the limit's key).
void check_run(const RuntimeConfig& config, const RuntimeParams& params, std::string_view prefix = "control");

//! One override of a runtime config: a `--set KEY=VALUE`, or a line of a `--set-file`.
struct ConfigOverride {
  std::string key;     //!< dotted key, e.g. "control.b", "safety.force_limit", "controllers.dpavic.b"
  std::string value;   //!< the value as YAML text
  std::string origin;  //!< "FILE:LINE" of an override file's key, for errors; empty for a `--set`
};

//! Loads the config from a YAML file with `overrides` applied in order (a later one wins), then
//! reads it as load_runtime_config does. Any key of the config may be set (`control.b`,
//! `control.force.desired`, `safety.force_limit`, ...). `controllers.<name>.<key>` — what `tune`
//! writes in tuned.yaml — is taken as `control.<key>` when the config has a `control:` section, so
//! a tuned set applies to a cell as it does to a scenario; without one it is left for the scenario
//! (`run` passes it to the scenario it loads). Throws std::invalid_argument as the loader does, the
//! message naming the override (its file and line, or `--set`) whose key or value is refused.
RuntimeConfig load_runtime_config(const std::string& path, const std::vector<ConfigOverride>& overrides);

//! Loads the config from a YAML file; unknown keys and bad values throw std::invalid_argument
//! naming the file, the key, the value and what is allowed. Paths in it (scenario, calibration,
//! output) are taken as given, relative to the working directory.
RuntimeConfig load_runtime_config(const std::string& path);
//! The endpoint "A.B.C.D:PORT" at `key` of `in`, or `fallback` when the key is not given; a bad one
//! fails through `in`, naming the key and its line (the runtime config and the fault proxy read theirs).
Endpoint read_endpoint(io::KeyReader& in, const std::string& key, const Endpoint& fallback);

//! Parses the config from YAML text (`source` names it in errors).
RuntimeConfig parse_runtime_config(const std::string& yaml, const std::string& source);

}  // namespace grindforce::runtime

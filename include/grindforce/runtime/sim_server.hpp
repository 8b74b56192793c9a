#pragma once
//! \file sim_server.hpp
//! \brief The simulated hardware behind the runtime's protocols (`grindforce sim-server`).
//!
//! A SimServer plays the sensor and the robot of a scenario on the endpoints the config names as
//! `sensor.remote` and `robot.remote`, speaking the protocols it names, to the controller at
//! `sensor.local` and `robot.local` (datagrams from anywhere else are dropped and counted). Its loop
//! runs on absolute deadlines at the scenario's sample time. Each cycle: take the controller's
//! newest command (grindforce: answer each with the robot's state), advance the plant one sample
//! with it, and publish what the sensor reads (grindforce: push a wrench record; ati-rdt: a record in
//! counts while streaming was requested) and, with kuka-rsi, the robot's message every RSI cycle.
//!
//! The plants (SimPlant): the scenario's 1-D robot, contact and sensor (with the tool's weight and
//! drift when `sensor.gravity` is enabled: the wrench in {S} is then Table 1's weight and Table 2's
//! drift at the orientation the surface gives, its z the 1-D chain's reading), or the Panda arm in
//! MuJoCo (`plant.model: panda`). The plant rests (its clock stopped, the sensor repeating its
//! first reading) until the first command arrives; from then on the sample order is the offline
//! simulation's: the wrench of sample k is measured at the position the commands up to sample k-1
//! produced, so a run reproduces the offline trace up to the delays the network adds.
//!
//! KUKA RSI as simulated: the robot sends `<Rob>` every `sim_server.rsi_cycle_ms` with IPOC (ms)
//! and `RIst` (the plant's TCP position in mm and the sensor's orientation as A B C; the 1-D plant's
//! nominal geometry starts at (400, 0, 200) mm and presses along -z of the base); an answer
//! echoing that IPOC before the next message is on time and its correction is applied, a missing
//! one is late (counted in `Delay`); `rsi_timeout_count` late answers in a row stop the robot: it
//! holds and sends no more.

#include <Eigen/Geometry>
#include <array>
#include <atomic>
#include <cstdint>
#include <memory>

#include "grindforce/runtime/config.hpp"
#include "grindforce/runtime/udp.hpp"
#include "grindforce/sim/scenario.hpp"

namespace grindforce::runtime {

//! What the simulated hardware measures after a sample.
struct PlantSample {
  std::array<double, 6> wrench{};  //!< the sensor's raw reading in {S}: fx fy fz [N], tx ty tz [N*m]
  Eigen::Vector3d position{Eigen::Vector3d::Zero()};  //!< TCP position in the base frame [m]
  Eigen::Quaterniond sensor_orientation{Eigen::Quaterniond::Identity()};  //!< {S} in the base frame
  double x_measured{0.0};  //!< position along the force axis, pressing-positive, 0 on the surface path [m]
  double f_contact{0.0};   //!< the true contact force [N]
};

//! What the controller last commanded.
struct PlantCommand {
  double x_command{0.0};  //!< position along the force axis [m]
  bool pose{false};       //!< the pose below was commanded
  Eigen::Vector3d position{Eigen::Vector3d::Zero()};  //!< TCP position [m]
  Eigen::Quaterniond orientation{Eigen::Quaterniond::Identity()};  //!< TCP orientation
};

//! A simulated plant stepped one control sample at a time; step() is real-time safe.
class SimPlant {
 public:
  //! Releases the plant.
  virtual ~SimPlant() = default;
  //! The measurement at rest at the start, before any command (taken once).
  virtual void initial(PlantSample& out) noexcept = 0;
  //! One sample with `command`, then the measurement; a pose command to a plant without poses
  //! moves it along the force axis (`command.x_command`).
  virtual void step(const PlantCommand& command, PlantSample& out) noexcept = 0;
  //! The start position along the force axis [m].
  virtual double x_start() const noexcept = 0;
};

//! The scenario's plant: 1-D, or the Panda (throws when the library was built without MuJoCo).
//! When `calibration_out` is set, the sensor calibration run on the simulated hardware (Table 1's
//! tool, Table 2's drift, noisy poses) is written there as `grindforce calibrate` YAML.
std::unique_ptr<SimPlant> make_sim_plant(const sim::Scenario& scenario, const std::string& calibration_out = {});

//! The simulated hardware.
class SimServer {
 public:
  //! Builds the plant and binds the sensor's and the robot's sockets (`sensor.remote`,
  //! `robot.remote`); throws on a bad scenario or a bind failure.
  SimServer(const RuntimeConfig& config, const sim::Scenario& scenario);
  //! Takes a plant and sockets already bound (for tests).
  SimServer(const RuntimeConfig& config, const sim::Scenario& scenario, std::unique_ptr<SimPlant> plant,
            UdpSocket sensor_socket, UdpSocket robot_socket);
  //! One cycle started at `now_ns`; real-time safe.
  void cycle(std::int64_t now_ns) noexcept;
  //! Runs until `stop`, the idle timeout after the last command, or the maximum duration.
  void run(const std::atomic<bool>* stop = nullptr);
  //! Commands applied.
  std::uint64_t commands() const noexcept { return commands_; }
  //! Datagrams dropped: from other sources, or malformed.
  std::uint64_t dropped() const noexcept { return dropped_; }
  //! kuka-rsi: answers that came late (or never), and whether the robot stopped for them.
  std::uint64_t rsi_late() const noexcept { return rsi_late_; }
  //! kuka-rsi: the robot stopped after `rsi_timeout_count` late answers in a row.
  bool rsi_stopped() const noexcept { return rsi_stopped_; }
  //! The port the sensor listens on.
  std::uint16_t sensor_port() const noexcept { return sensor_socket_.local_port(); }
  //! The port the robot listens on.
  std::uint16_t robot_port() const noexcept { return robot_socket_.local_port(); }

 private:
  // takes the controller's sensor requests (ati-rdt) and publishes the wrench
  void serve_sensor() noexcept;
  // takes the controller's commands (answering grindforce ones with the state)
  void take_commands(std::int64_t now_ns) noexcept;
  // kuka-rsi: the robot's message of this RSI cycle, and the lateness bookkeeping
  void rsi_cycle() noexcept;
  // grindforce: the state record answering command `sequence` sent at `timestamp_ns`
  void send_state(std::uint32_t sequence, std::uint64_t timestamp_ns) noexcept;

  RuntimeConfig config_;
  double ts_{0.001};
  std::unique_ptr<SimPlant> plant_;
  UdpSocket sensor_socket_;
  UdpSocket robot_socket_;
  sockaddr_in sensor_peer_{};
  sockaddr_in robot_peer_{};
  PlantSample sample_{};
  PlantCommand command_{};
  std::uint64_t k_{0};
  bool started_{false};
  std::uint32_t wrench_sequence_{0};
  std::uint32_t state_sequence_{0};
  std::uint64_t commands_{0};
  std::uint64_t dropped_{0};
  bool have_command_{false};
  std::uint32_t last_command_sequence_{0};
  std::int64_t last_command_ns_{0};
  // ati-rdt
  bool rdt_streaming_{false};
  std::uint32_t rdt_remaining_{0};  // records left to send; 0 while streaming: forever
  std::array<double, 6> rdt_bias_{};
  // kuka-rsi
  int rsi_period_cycles_{4};
  std::uint64_t rsi_ipoc_{0};
  bool rsi_waiting_{false};
  int rsi_late_in_row_{0};
  std::uint64_t rsi_late_{0};
  bool rsi_stopped_{false};
};

}  // namespace grindforce::runtime

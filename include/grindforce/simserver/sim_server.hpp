#pragma once
//! \file sim_server.hpp
//! \brief The simulated hardware behind the runtime's protocols (`grindforce sim-server`): the
//! scenario's plant (SimPlant, the plant table's row with the one sensor chain) played as the sensor
//! and the robot on `sensor.remote` and `robot.remote`, through the peers of the protocol table's rows
//! (it knows no protocol itself), on absolute deadlines at the sample time (docs/runtime.md).

#include <Eigen/Geometry>
#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>

#include "grindforce/runtime/config.hpp"
#include "grindforce/runtime/hardware_peer.hpp"
#include "grindforce/runtime/udp.hpp"
#include "grindforce/sim/scenario.hpp"
#include "grindforce/sim/sensor_chain.hpp"

namespace grindforce::simserver {

using runtime::RuntimeConfig;
using runtime::UdpSocket;

using runtime::PlantCommand;
using runtime::PlantSample;

//! The scenario's plant and sensor chain as the hardware reports them; step() is real-time safe.
class SimPlant {
 public:
  //! Builds the plant by its row (throws std::invalid_argument, e.g. an arm in a build without
  //! MuJoCo). When `calibration_out` is set, the sensor calibration run on the simulated arm
  //! (Table 1's tool, Table 2's drift, noisy poses) is written there as `grindforce calibrate` YAML.
  explicit SimPlant(const sim::Scenario& scenario, const std::string& calibration_out = {});
  //! The measurement at rest at the start, before any command (taken once).
  void initial(PlantSample& out) const noexcept;
  //! One sample with `command`, then the measurement; a pose command to a plant without poses
  //! moves it along the force axis (`command.x_command`).
  void step(const PlantCommand& command, PlantSample& out) noexcept;
  //! The start position along the force axis [m].
  double x_start() const noexcept { return x_start_; }

 private:
  void read(PlantSample& out) const noexcept;

  sim::SensedPlant hardware_;
  sim::PlantCommand command_{};
  double x_start_{0.0};
};

//! The scenario's plant (see SimPlant).
std::unique_ptr<SimPlant> make_sim_plant(const sim::Scenario& scenario, const std::string& calibration_out = {});

//! The simulated hardware.
class SimServer {
 public:
  //! Builds the plant and binds the sensor's and the robot's sockets (`sensor.remote`,
  //! `robot.remote`; a kuka-rsi robot, as a KR C4, binds `robot.remote`'s address with a port the
  //! kernel picks and sends from it); throws on a bad scenario or a bind failure.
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
  std::uint64_t dropped() const noexcept { return sensor_->dropped() + robot_->dropped(); }
  //! The robot's side of its protocol (its own counters: its protocol's peer.hpp).
  const runtime::RobotPeer& robot() const noexcept { return *robot_; }
  //! The robot protocol's own counts for the closing line (RobotPeer::summary()); empty: none.
  std::string robot_summary() const;
  //! The port the sensor listens on.
  std::uint16_t sensor_port() const noexcept { return sensor_->port(); }
  //! The port the robot listens on.
  std::uint16_t robot_port() const noexcept { return robot_->port(); }

 private:
  RuntimeConfig config_;
  double ts_{0.001};
  std::unique_ptr<SimPlant> plant_;
  std::unique_ptr<runtime::SensorPeer> sensor_;
  std::unique_ptr<runtime::RobotPeer> robot_;
  PlantSample sample_{};
  PlantCommand command_{};
  std::uint64_t k_{0};
  bool started_{false};
  bool have_command_{false};
  std::uint64_t commands_{0};
  std::int64_t last_command_ns_{0};
};

}  // namespace grindforce::simserver

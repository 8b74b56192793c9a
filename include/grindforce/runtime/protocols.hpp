#pragma once
//! \file protocols.hpp
//! \brief The protocol table: per protocol one row (its name, its link, its simulated peer, the hook
//! that reads its own config block, what it needs of the shared code); each protocol's files live in
//! protocols/<name>/ (codec, link, peer, config). The config reader, the link factories, the
//! sim-server and every message read the rows, never a protocol by name (docs/runtime.md).

#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "grindforce/runtime/config.hpp"
#include "grindforce/runtime/hardware_peer.hpp"
#include "grindforce/runtime/protocol_settings.hpp"
#include "grindforce/runtime/robot_link.hpp"
#include "grindforce/runtime/sensor_link.hpp"

namespace grindforce::runtime {

//! One sensor protocol.
struct SensorProtocolInfo {
  SensorProtocol protocol{SensorProtocol::grindforce};  //!< the enumerator (a registered row's: given to it)
  std::string_view name{};                              //!< the config's `sensor.protocol` value
  //! the controller's side, on a bound socket, talking to `config.remote`
  std::unique_ptr<SensorLink> (*make_link)(const SensorLinkConfig& config, UdpSocket socket){nullptr};
  //! the sensor's side, on a bound socket, talking to `config.sensor.local`
  std::unique_ptr<SensorPeer> (*make_peer)(const RuntimeConfig& config, UdpSocket socket){nullptr};
  //! reads the protocol's own `sensor.*` keys into its block of `settings` (every row's, whatever
  //! the protocol chosen); nullptr: it has none
  void (*read_config)(ConfigSection& sensor, ProtocolSettingsSet& settings){nullptr};
};

//! One robot protocol.
struct RobotProtocolInfo {
  RobotProtocol protocol{RobotProtocol::grindforce};  //!< the enumerator (a registered row's: given to it)
  std::string_view name{};                            //!< the config's `robot.protocol` value
  bool pose_commands{false};                          //!< takes `robot.command: pose`
  std::string_view pose_refusal{};                    //!< without pose commands: why, for the refusal ("it takes ...")
  //! the robot sends first, from a port of its own: the sim-server binds `robot.remote`'s address
  //! with a port the kernel picks
  bool speaks_first{false};
  //! the controller's side, on a bound socket, talking to `config.remote`, the start at `x_reference` [m]
  std::unique_ptr<RobotLink> (*make_link)(const RobotLinkConfig& config, double x_reference, UdpSocket socket){nullptr};
  //! the robot's side, on a bound socket, at sample time `ts` [s], the start at `x_start` [m]
  std::unique_ptr<RobotPeer> (*make_peer)(const RuntimeConfig& config, double ts, double x_start,
                                          UdpSocket socket){nullptr};
  //! reads the protocol's own `robot.*` keys into its block of `settings`; nullptr: none
  void (*read_config)(ConfigSection& robot, ProtocolSettingsSet& settings){nullptr};
  //! reads its simulated robot's own `sim_server.*` keys into its block of `settings`; nullptr: none
  void (*read_server_config)(ConfigSection& sim_server, ProtocolSettingsSet& settings){nullptr};
  //! where the robot is, for messages; nullptr: `robot.remote` as ADDRESS:PORT
  std::string (*describe_remote)(const RobotLinkConfig& config){nullptr};
  std::string_view sim_note{};  //!< what `sim-server` says of its simulated robot at the start; empty: nothing
};

//! Every sensor protocol, in enumerator order (the built-in ones, then those registered).
const std::deque<SensorProtocolInfo>& sensor_protocols() noexcept;
//! Every robot protocol, in enumerator order (the built-in ones, then those registered).
const std::deque<RobotProtocolInfo>& robot_protocols() noexcept;
//! Adds a sensor protocol (a test's, an integrator's) after the others and returns its enumerator;
//! before any config names it, never while a loop runs. Throws std::invalid_argument when the name
//! is taken, empty, or a factory is missing.
SensorProtocol register_sensor_protocol(SensorProtocolInfo row);
//! Adds a robot protocol after the others and returns its enumerator (as register_sensor_protocol).
RobotProtocol register_robot_protocol(RobotProtocolInfo row);
//! The entry of `p`.
const SensorProtocolInfo& sensor_protocol(SensorProtocol p) noexcept;
//! The entry of `p`.
const RobotProtocolInfo& robot_protocol(RobotProtocol p) noexcept;
//! The sensor protocol called `name`, or std::nullopt.
std::optional<SensorProtocol> sensor_protocol_named(std::string_view name) noexcept;
//! The robot protocol called `name`, or std::nullopt.
std::optional<RobotProtocol> robot_protocol_named(std::string_view name) noexcept;
//! Every sensor protocol's name, joined by `separator`.
std::string sensor_protocol_names(std::string_view separator = ", ");
//! Every robot protocol's name, joined by `separator`.
std::string robot_protocol_names(std::string_view separator = ", ");
//! Where the robot of `config` is, for messages (its row's describe_remote, or ADDRESS:PORT).
std::string describe_robot_remote(const RobotLinkConfig& config);

}  // namespace grindforce::runtime

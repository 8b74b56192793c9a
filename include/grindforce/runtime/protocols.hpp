#pragma once
//! \file protocols.hpp
//! \brief The one list of wire protocols: per protocol its name, its link (the controller's side)
//! and its peer (the hardware's side, as the sim-server plays it); the codec is the protocol's own
//! header (protocol.hpp, ati_rdt.hpp, kuka_rsi.hpp).
//!
//! The config reader, the link factories, the sim-server and every message read this list, so a
//! new protocol is one codec, one link, one peer and one row here.

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "grindforce/runtime/config.hpp"
#include "grindforce/runtime/hardware_peer.hpp"
#include "grindforce/runtime/robot_link.hpp"
#include "grindforce/runtime/sensor_link.hpp"

namespace grindforce::runtime {

//! One sensor protocol.
struct SensorProtocolInfo {
  SensorProtocol protocol{SensorProtocol::grindforce};  //!< the enumerator
  std::string_view name;                                //!< the config's `sensor.protocol` value
  //! the controller's side, on a bound socket, talking to `config.remote`
  std::unique_ptr<SensorLink> (*make_link)(const SensorLinkConfig& config, UdpSocket socket);
  //! the sensor's side, on a bound socket, talking to `config.sensor.local`
  std::unique_ptr<SensorPeer> (*make_peer)(const RuntimeConfig& config, UdpSocket socket);
};

//! One robot protocol.
struct RobotProtocolInfo {
  RobotProtocol protocol{RobotProtocol::grindforce};  //!< the enumerator
  std::string_view name;                              //!< the config's `robot.protocol` value
  bool pose_commands{false};                          //!< takes `robot.command: pose`
  //! the controller's side, on a bound socket, talking to `config.remote`, the start at `x_reference` [m]
  std::unique_ptr<RobotLink> (*make_link)(const RobotLinkConfig& config, double x_reference, UdpSocket socket);
  //! the robot's side, on a bound socket, at sample time `ts` [s], the start at `x_start` [m]
  std::unique_ptr<RobotPeer> (*make_peer)(const RuntimeConfig& config, double ts, double x_start, UdpSocket socket);
};

//! Every sensor protocol, in enumerator order.
const std::array<SensorProtocolInfo, 2>& sensor_protocols() noexcept;
//! Every robot protocol, in enumerator order.
const std::array<RobotProtocolInfo, 2>& robot_protocols() noexcept;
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

}  // namespace grindforce::runtime

#pragma once
//! \file link.hpp
//! \brief The controller's side of the grindforce protocols: the wrench stream and the robot link.

#include <cstdint>

#include "grindforce/runtime/robot_link.hpp"
#include "grindforce/runtime/sensor_link.hpp"
#include "grindforce/runtime/udp.hpp"

namespace grindforce::runtime {

//! The grindforce wrench stream (72-byte records, protocol.hpp).
class GrindforceSensorLink final : public SensorLink {
 public:
  //! Takes the bound socket and the sensor's address.
  GrindforceSensorLink(UdpSocket socket, const sockaddr_in& sensor);
  bool poll(WrenchSample& out, std::uint32_t& gap) noexcept override;

 private:
  UdpSocket socket_;
  sockaddr_in sensor_{};
};

//! grindforce position commands (axis or pose) and robot-state records.
class GrindforceRobotLink final : public RobotLink {
 public:
  //! Takes the bound socket and the robot's address.
  GrindforceRobotLink(UdpSocket socket, const sockaddr_in& robot);
  bool poll(RobotFeedback& out) noexcept override;
  std::int64_t send(const RobotCommand& command) noexcept override;

 private:
  UdpSocket socket_;
  sockaddr_in robot_{};
  std::uint32_t sequence_{0};
};

}  // namespace grindforce::runtime

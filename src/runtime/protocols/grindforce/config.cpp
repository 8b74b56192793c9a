#include "grindforce/runtime/protocols/grindforce/config.hpp"

#include "grindforce/runtime/protocols/grindforce/link.hpp"
#include "grindforce/runtime/protocols/grindforce/peer.hpp"

namespace grindforce::runtime {
namespace {

// the wrench stream: the link and the sensor
std::unique_ptr<SensorLink> make_sensor_link(const SensorLinkConfig& c, UdpSocket socket) {
  return std::make_unique<GrindforceSensorLink>(std::move(socket), c.remote.to_sockaddr());
}
std::unique_ptr<SensorPeer> make_sensor_peer(const RuntimeConfig& c, UdpSocket socket) {
  return std::make_unique<GrindforceSensorPeer>(std::move(socket), c.sensor.local.to_sockaddr());
}
// commands and state: the link and the robot
std::unique_ptr<RobotLink> make_robot_link(const RobotLinkConfig& c, double, UdpSocket socket) {
  return std::make_unique<GrindforceRobotLink>(std::move(socket), c.remote.to_sockaddr());
}
std::unique_ptr<RobotPeer> make_robot_peer(const RuntimeConfig& c, double, double, UdpSocket socket) {
  return std::make_unique<GrindforceRobotPeer>(std::move(socket), c.robot.local.to_sockaddr());
}

const SensorProtocolInfo kSensorRow{
    .protocol = SensorProtocol::grindforce,
    .name = "grindforce",
    .make_link = make_sensor_link,
    .make_peer = make_sensor_peer,
};
const RobotProtocolInfo kRobotRow{
    .protocol = RobotProtocol::grindforce,
    .name = "grindforce",
    .pose_commands = true,
    .make_link = make_robot_link,
    .make_peer = make_robot_peer,
};

}  // namespace

const SensorProtocolInfo& grindforce_sensor_row() noexcept { return kSensorRow; }
const RobotProtocolInfo& grindforce_robot_row() noexcept { return kRobotRow; }

}  // namespace grindforce::runtime

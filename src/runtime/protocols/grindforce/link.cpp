#include "grindforce/runtime/protocols/grindforce/link.hpp"

#include "grindforce/runtime/clock.hpp"
#include "grindforce/runtime/protocols/grindforce/codec.hpp"

namespace grindforce::runtime {

GrindforceSensorLink::GrindforceSensorLink(UdpSocket socket, const sockaddr_in& sensor)
    : socket_(std::move(socket)), sensor_(sensor) {
  socket_.connect(sensor_);
}

bool GrindforceSensorLink::poll(WrenchSample& out, std::uint32_t& gap) noexcept {
  std::array<std::uint8_t, 256> buffer{};
  DropCounters drops = this->drops();
  bool fresh = false;
  begin_batch();
  receive_from(socket_, PeerFilter{sensor_}, buffer, drops,
               [&](std::span<const std::uint8_t> datagram, const sockaddr_in&) {
                 // one wrench record, checked whatever its sequence, used when it is the newest
                 WrenchPacket w;
                 if (decode(datagram, w) != DecodeResult::ok) {
                   ++counters_.malformed;
                   return;
                 }
                 const WrenchSample sample{w.sequence, w.status != 0, w.wrench};
                 keep(sample);
                 if (!accept(w.sequence, gap)) return;
                 out = sample;
                 fresh = true;
               });
  count(drops);
  return fresh;
}

GrindforceRobotLink::GrindforceRobotLink(UdpSocket socket, const sockaddr_in& robot)
    : socket_(std::move(socket)), robot_(robot) {
  socket_.connect(robot_);
}

bool GrindforceRobotLink::poll(RobotFeedback& out) noexcept {
  std::array<std::uint8_t, 256> buffer{};
  DropCounters drops = this->drops();
  bool reported = false;
  receive_from(socket_, PeerFilter{robot_}, buffer, drops,
               [&](std::span<const std::uint8_t> datagram, const sockaddr_in&) {
                 // one state record; an older one than the last is late
                 RobotStatePacket s;
                 if (decode(datagram, s) != DecodeResult::ok) {
                   ++counters_.malformed;
                   return;
                 }
                 std::uint32_t gap = 0;
                 if (!accept(s.sequence, gap)) return;
                 // the report: position, pose when given, the true contact force when simulated, the status
                 out.x_measured = s.x_measured;
                 out.pose_valid = (s.content & kStatePoseValid) != 0;
                 if (out.pose_valid) {
                   out.position = Eigen::Vector3d(s.position[0], s.position[1], s.position[2]);
                   out.sensor_orientation = Eigen::Quaterniond(s.sensor_orientation[0], s.sensor_orientation[1],
                                                               s.sensor_orientation[2], s.sensor_orientation[3]);
                 }
                 out.contact_valid = (s.content & kStateContactValid) != 0;
                 out.f_contact = out.contact_valid ? s.f_contact : 0.0;
                 out.error = s.status != 0;
                 // a state sent before any command (the robot announcing itself) echoes no command
                 out.latency_ns = s.command_timestamp_ns == 0
                                      ? -1
                                      : monotonic_ns() - static_cast<std::int64_t>(s.command_timestamp_ns);
                 reported = true;
               });
  count(drops);
  return reported;
}

std::int64_t GrindforceRobotLink::send(const RobotCommand& command) noexcept {
  // the position along the force axis, or the whole pose
  const auto now = static_cast<std::uint64_t>(monotonic_ns());
  if (!command.pose) {
    std::array<std::uint8_t, kCommandSize> bytes{};
    encode(CommandPacket{sequence_++, 0, now, command.x_command}, bytes);
    socket_.send_to(bytes, robot_);
    return -1;
  }
  PoseCommandPacket p;
  p.sequence = sequence_++;
  p.timestamp_ns = now;
  p.x_command = command.x_command;
  p.position = {command.position.x(), command.position.y(), command.position.z()};
  const Eigen::Quaterniond q = command.orientation.normalized();
  p.orientation = {q.w(), q.x(), q.y(), q.z()};
  std::array<std::uint8_t, kPoseSize> bytes{};
  encode(p, bytes);
  socket_.send_to(bytes, robot_);
  return -1;
}

}  // namespace grindforce::runtime

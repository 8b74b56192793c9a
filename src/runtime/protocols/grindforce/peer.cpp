#include "grindforce/runtime/protocols/grindforce/peer.hpp"

#include "grindforce/runtime/clock.hpp"
#include "grindforce/runtime/protocols/grindforce/codec.hpp"

namespace grindforce::runtime {
namespace {

// the longest datagram taken in; a longer one is dropped as too long for any record [bytes]
constexpr std::size_t kLongestDatagram = 2048;

}  // namespace

void GrindforceSensorPeer::serve(std::uint64_t, const PlantSample& sample) noexcept {
  // push every sample
  WrenchPacket w;
  w.sequence = sequence_++;
  w.timestamp_ns = static_cast<std::uint64_t>(monotonic_ns());
  w.wrench = sample.wrench;
  std::array<std::uint8_t, kWrenchSize> bytes{};
  encode(w, bytes);
  socket_.send_to(bytes, controller_);
}

void GrindforceRobotPeer::send_state(const PlantSample& sample, std::uint32_t sequence,
                                     std::uint64_t timestamp_ns) noexcept {
  RobotStatePacket s;
  s.sequence = state_sequence_++;
  s.timestamp_ns = static_cast<std::uint64_t>(monotonic_ns());
  s.command_sequence = sequence;
  s.command_timestamp_ns = timestamp_ns;
  s.content = kStatePoseValid | kStateContactValid;
  s.x_measured = sample.x_measured;
  s.position = {sample.position.x(), sample.position.y(), sample.position.z()};
  const Eigen::Quaterniond& q = sample.sensor_orientation;
  s.sensor_orientation = {q.w(), q.x(), q.y(), q.z()};
  s.f_contact = sample.f_contact;
  std::array<std::uint8_t, kStateSize> bytes{};
  encode(s, bytes);
  socket_.send_to(bytes, controller_);
}

std::uint32_t GrindforceRobotPeer::take_commands(const PlantSample&, PlantCommand& command) noexcept {
  // an axis or a pose command, the newest by sequence, each answered with the state
  std::array<std::uint8_t, kLongestDatagram + 1> buffer{};
  DropCounters drops;
  std::uint32_t applied = 0;
  receive_from(
      socket_, PeerFilter{controller_}, buffer, drops, [&](std::span<const std::uint8_t> datagram, const sockaddr_in&) {
        std::uint32_t sequence = 0;
        std::uint64_t timestamp = 0;
        PlantCommand next = command;
        CommandPacket c;
        PoseCommandPacket p;
        if (decode(datagram, c) == DecodeResult::ok) {
          sequence = c.sequence;
          timestamp = c.timestamp_ns;
          next.pose = false;
          next.x_command = c.x_command;
        } else if (decode(datagram, p) == DecodeResult::ok) {
          sequence = p.sequence;
          timestamp = p.timestamp_ns;
          next.pose = true;
          next.x_command = p.x_command;
          next.position = Eigen::Vector3d(p.position[0], p.position[1], p.position[2]);
          next.orientation = Eigen::Quaterniond(p.orientation[0], p.orientation[1], p.orientation[2], p.orientation[3]);
        } else {
          ++dropped_;
          return;
        }
        if (have_command_ && static_cast<std::int32_t>(sequence - last_sequence_) <= 0) return;
        have_command_ = true;
        last_sequence_ = sequence;
        command = next;
        ++applied;
        // answered in publish(), with the state after this cycle's step
        answer_pending_ = true;
        answer_sequence_ = sequence;
        answer_timestamp_ = timestamp;
      });
  dropped_ += drops.foreign + drops.oversize;
  return applied;
}

void GrindforceRobotPeer::publish(std::uint64_t, const PlantSample& sample) noexcept {
  // the robot announces itself at rest; from the first command on, it answers the cycle's newest
  // command with the state the wrench of the same cycle is measured at
  if (!have_command_) {
    send_state(sample, 0, 0);
  } else if (answer_pending_) {
    send_state(sample, answer_sequence_, answer_timestamp_);
    answer_pending_ = false;
  }
}

}  // namespace grindforce::runtime

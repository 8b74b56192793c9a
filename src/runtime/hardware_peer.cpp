#include "grindforce/runtime/hardware_peer.hpp"

#include <cmath>
#include <span>

#include "grindforce/runtime/ati_rdt.hpp"
#include "grindforce/runtime/clock.hpp"
#include "grindforce/runtime/kuka_rsi.hpp"
#include "grindforce/runtime/protocol.hpp"
#include "grindforce/runtime/robot_link.hpp"

namespace grindforce::runtime {
namespace {

// a datagram's bytes as a span
std::span<const std::uint8_t> bytes_of(const char* text, std::size_t n) noexcept {
  return {reinterpret_cast<const std::uint8_t*>(text), n};
}

}  // namespace

void HardwarePeer::connect_to_controller() {
  if (controller_.sin_addr.s_addr != htonl(INADDR_ANY)) socket_.connect(controller_);
}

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

void AtiRdtSensorPeer::serve(std::uint64_t k, const PlantSample& sample) noexcept {
  // requests start, stop and bias the stream
  // from anyone, as a Net F/T: stock clients ask from an ephemeral port and are answered there
  std::array<std::uint8_t, 64> buffer{};
  DropCounters drops;
  PeerFilter anyone;
  anyone.any_source = true;
  receive_from(socket_, anyone, buffer, drops, [&](std::span<const std::uint8_t> datagram, const sockaddr_in& from) {
    RdtRequest r;
    if (decode(datagram, r) != DecodeResult::ok) {
      ++dropped_;
      return;
    }
    if (r.command == RdtCommand::stop) streaming_ = false;
    if (r.command == RdtCommand::start_realtime || r.command == RdtCommand::start_buffered) {
      streaming_ = true;
      remaining_ = r.sample_count;
      client_ = from;
    }
    if (r.command == RdtCommand::set_bias) bias_ = sample.wrench;
  });
  dropped_ += drops.foreign + drops.oversize;
  if (!streaming_) return;
  // one record in counts, biased as requested
  std::array<double, 6> biased = sample.wrench;
  for (std::size_t i = 0; i < 6; ++i) biased[i] -= bias_[i];
  RdtRecord record;
  record.rdt_sequence = sequence_++;
  // a reading that cannot be put in counts is a sensor error, as a saturated transducer's
  bool finite = true;
  for (double v : biased) finite = finite && std::isfinite(v);
  record.status = finite ? 0u : 0x80000000u;
  record.ft_sequence = static_cast<std::uint32_t>(k);
  record.counts = rdt_counts(biased, counts_per_force_, counts_per_torque_);
  std::array<std::uint8_t, kRdtRecordSize> bytes{};
  encode(record, bytes);
  socket_.send_to(bytes, client_);
  if (remaining_ > 0 && --remaining_ == 0) streaming_ = false;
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
  std::array<std::uint8_t, kRsiMaxMessage + 1> buffer{};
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

KukaRsiRobotPeer::KukaRsiRobotPeer(UdpSocket socket, const sockaddr_in& controller, const RuntimeConfig& config,
                                   double ts, double x_start)
    : RobotPeer(std::move(socket), controller),
      axis_(config.robot.rsi_axis),
      cycle_ms_(config.server.rsi_cycle_ms),
      timeout_count_(config.server.rsi_timeout_count),
      x_start_(x_start),
      period_samples_(std::max(1, static_cast<int>(std::lround(config.server.rsi_cycle_ms * 1e-3 / ts)))) {
  connect_to_controller();
}

std::uint32_t KukaRsiRobotPeer::take_commands(const PlantSample&, PlantCommand& command) noexcept {
  // the answer to the message just sent, applied when it echoes its IPOC
  std::array<std::uint8_t, kRsiMaxMessage + 1> buffer{};
  DropCounters drops;
  std::uint32_t applied = 0;
  receive_from(socket_, PeerFilter{controller_}, buffer, drops,
               [&](std::span<const std::uint8_t> datagram, const sockaddr_in&) {
                 RsiSensorMessage m;
                 if (decode(datagram, m) != DecodeResult::ok || m.ipoc != ipoc_ || !waiting_ || stopped_) {
                   ++dropped_;
                   return;
                 }
                 waiting_ = false;
                 late_in_row_ = 0;
                 // axis corrections are not simulated: counted, never applied (an AK-only answer moves nothing)
                 if (m.has_ak) ++ak_ignored_;
                 if (!m.has_rkorr) return;
                 const Eigen::Vector3d correction_mm(m.rkorr[0], m.rkorr[1], m.rkorr[2]);
                 command.pose = false;
                 command.x_command = x_start_ + axis_.dot(correction_mm) * 1e-3;
                 ++applied;
               });
  dropped_ += drops.foreign + drops.oversize;
  return applied;
}

void KukaRsiRobotPeer::publish(std::uint64_t k, const PlantSample& sample) noexcept {
  // the robot's cycle: an unanswered message is late; too many in a row stop the robot
  if (stopped_ || k % static_cast<std::uint64_t>(period_samples_) != 0) return;
  if (waiting_) {
    ++late_;
    if (++late_in_row_ >= timeout_count_) {
      stopped_ = true;
      waiting_ = false;
      return;
    }
  }
  // the message: IPOC in ms, the TCP in mm and the sensor's orientation as A B C
  ipoc_ += static_cast<std::uint64_t>(std::llround(cycle_ms_));
  RsiRobotMessage m;
  const Eigen::Vector3d abc = quaternion_to_kuka_abc(sample.sensor_orientation);
  m.rist = {sample.position.x() * 1e3, sample.position.y() * 1e3, sample.position.z() * 1e3, abc.x(), abc.y(), abc.z()};
  m.delay = static_cast<std::uint32_t>(late_);
  m.ipoc = ipoc_;
  std::array<char, kRsiMaxMessage> text{};
  const std::size_t n = encode(m, text);
  if (n > 0) socket_.send_to(bytes_of(text.data(), n), controller_);
  waiting_ = true;
}

}  // namespace grindforce::runtime

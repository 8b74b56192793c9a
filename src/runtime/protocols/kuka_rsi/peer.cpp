#include "grindforce/runtime/protocols/kuka_rsi/peer.hpp"

#include <algorithm>
#include <cmath>
#include <span>
#include <typeinfo>

#include <fmt/format.h>

#include "grindforce/runtime/protocols/kuka_rsi/codec.hpp"
#include "grindforce/runtime/protocols/kuka_rsi/config.hpp"
#include "grindforce/runtime/protocols/kuka_rsi/link.hpp"

namespace grindforce::runtime {

namespace {

// a datagram's bytes as a span
std::span<const std::uint8_t> bytes_of(const char* text, std::size_t n) noexcept {
  return {reinterpret_cast<const std::uint8_t*>(text), n};
}

}  // namespace

KukaRsiRobotPeer::KukaRsiRobotPeer(UdpSocket socket, const sockaddr_in& controller, const RuntimeConfig& config,
                                   double ts, double x_start)
    : RobotPeer(std::move(socket), controller),
      axis_(config.robot.settings.get<KukaRsiSettings>().axis),
      cycle_ms_(config.server.settings.get<KukaRsiSimSettings>().cycle_ms),
      timeout_count_(config.server.settings.get<KukaRsiSimSettings>().timeout_count),
      x_start_(x_start),
      period_samples_(std::max(1, static_cast<int>(std::lround(cycle_ms_ * 1e-3 / ts)))) {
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
                 if (decode(datagram, m) != DecodeResult::ok || m.ipoc != ipoc_ || !waiting_ || diagnostics_.stopped) {
                   ++dropped_;
                   return;
                 }
                 waiting_ = false;
                 late_in_row_ = 0;
                 // axis corrections are not simulated: counted, never applied (an AK-only answer moves nothing)
                 if (m.has_ak) ++diagnostics_.ak_ignored;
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
  if (diagnostics_.stopped || k % static_cast<std::uint64_t>(period_samples_) != 0) return;
  if (waiting_) {
    ++diagnostics_.late;
    if (++late_in_row_ >= timeout_count_) {
      diagnostics_.stopped = true;
      waiting_ = false;
      return;
    }
  }
  // the message: IPOC in ms, the TCP in mm and the sensor's orientation as A B C
  ipoc_ += static_cast<std::uint64_t>(std::llround(cycle_ms_));
  RsiRobotMessage m;
  const Eigen::Vector3d abc = quaternion_to_kuka_abc(sample.sensor_orientation);
  m.rist = {sample.position.x() * 1e3, sample.position.y() * 1e3, sample.position.z() * 1e3, abc.x(), abc.y(), abc.z()};
  m.delay = static_cast<std::uint32_t>(diagnostics_.late);
  m.ipoc = ipoc_;
  std::array<char, kRsiMaxMessage> text{};
  const std::size_t n = encode(m, text);
  if (n > 0) socket_.send_to(bytes_of(text.data(), n), controller_);
  waiting_ = true;
}

std::string KukaRsiRobotPeer::summary() const {
  // the answers' axis corrections and the late ones
  std::string out;
  if (diagnostics_.ak_ignored > 0)
    out += fmt::format(", {} answers carried AK axis corrections (ignored)", diagnostics_.ak_ignored);
  if (diagnostics_.late > 0 || diagnostics_.stopped)
    out += fmt::format(", {} late answers{}", diagnostics_.late, diagnostics_.stopped ? " (the robot stopped)" : "");
  return out;
}

const KukaRsiDiagnostics& kuka_rsi_diagnostics(const RobotPeer& peer) {
  return dynamic_cast<const KukaRsiRobotPeer&>(peer).diagnostics();
}

}  // namespace grindforce::runtime

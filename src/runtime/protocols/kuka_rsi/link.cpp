#include "grindforce/runtime/protocols/kuka_rsi/link.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "grindforce/runtime/clock.hpp"
#include "grindforce/runtime/protocols/kuka_rsi/config.hpp"

namespace grindforce::runtime {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

}  // namespace

Eigen::Quaterniond kuka_abc_to_quaternion(double a_deg, double b_deg, double c_deg) noexcept {
  return Eigen::Quaterniond(Eigen::AngleAxisd(a_deg * kDeg, Eigen::Vector3d::UnitZ()) *
                            Eigen::AngleAxisd(b_deg * kDeg, Eigen::Vector3d::UnitY()) *
                            Eigen::AngleAxisd(c_deg * kDeg, Eigen::Vector3d::UnitX()));
}

Eigen::Vector3d quaternion_to_kuka_abc(const Eigen::Quaterniond& q) noexcept {
  // R = Rz(A) Ry(B) Rx(C): B from r20, A and C from the rest (C = 0 at the gimbal lock)
  const Eigen::Matrix3d r = q.normalized().toRotationMatrix();
  const double b = std::asin(std::clamp(-r(2, 0), -1.0, 1.0));
  double a = 0.0, c = 0.0;
  if (std::abs(r(2, 0)) < 1.0 - 1e-12) {
    a = std::atan2(r(1, 0), r(0, 0));
    c = std::atan2(r(2, 1), r(2, 2));
  } else {
    a = std::atan2(-r(0, 1), r(1, 1));
  }
  return {a / kDeg, b / kDeg, c / kDeg};
}

KukaRsiRobotLink::KukaRsiRobotLink(UdpSocket socket, const RobotLinkConfig& config, double x_reference)
    : socket_(std::move(socket)),
      axis_(config.settings.get<KukaRsiSettings>().axis.normalized()),
      x_reference_(x_reference) {
  // the robot's address with any source port, or the one configured (then the kernel filters)
  const KukaRsiSettings& s = config.settings.get<KukaRsiSettings>();
  robot_.peer = Endpoint{config.remote.address, s.source_port}.to_sockaddr();
  robot_.any_port = s.source_port == 0;
  if (!robot_.any_port) socket_.connect(robot_.peer);
  answer_to_ = robot_.peer;
  if (!valid_rsi_sen_type(s.sen_type))
    throw std::invalid_argument("robot.rsi_sen_type: '" + s.sen_type + "' is not an XML name of at most " +
                                std::to_string(kRsiMaxSenType) + " characters");
  sen_type_size_ = s.sen_type.size();
  std::copy_n(s.sen_type.data(), sen_type_size_, sen_type_.data());
}

bool KukaRsiRobotLink::poll(RobotFeedback& out) noexcept {
  std::array<std::uint8_t, kRsiMaxMessage + 1> buffer{};
  DropCounters drops = this->drops();
  bool reported = false;
  receive_from(socket_, robot_, buffer, drops, [&](std::span<const std::uint8_t> datagram, const sockaddr_in& from) {
    // one robot message; an IPOC not after the last one is late
    RsiRobotMessage m;
    if (decode(datagram, m) != DecodeResult::ok) {
      ++counters_.malformed;
      return;
    }
    if (have_start_ && m.ipoc <= ipoc_) {
      ++counters_.late;
      return;
    }
    ++counters_.received;
    // the pose of the first message is the correction's origin
    const Eigen::Vector3d p_mm(m.rist[0], m.rist[1], m.rist[2]);
    if (!have_start_) start_mm_ = p_mm;
    have_start_ = true;
    // a message answered late leaves the previous one unanswered: the robot counts it
    pending_ = true;
    ipoc_ = m.ipoc;
    answer_to_ = from;
    arrival_ns_ = monotonic_ns();
    out.x_measured = x_reference_ + axis_.dot(p_mm - start_mm_) * 1e-3;
    out.pose_valid = true;
    out.position = p_mm * 1e-3;
    out.sensor_orientation = kuka_abc_to_quaternion(m.rist[3], m.rist[4], m.rist[5]);
    out.contact_valid = false;
    out.error = false;
    out.latency_ns = -1;
    out.late_answers = m.delay;
    reported = true;
  });
  count(drops);
  return reported;
}

std::int64_t KukaRsiRobotLink::send(const RobotCommand& command) noexcept {
  // one answer per robot message: the correction along the pressing axis, the IPOC echoed
  if (!pending_) return -1;
  RsiSensorMessage m;
  const Eigen::Vector3d correction_mm = axis_ * ((command.x_command - x_reference_) * 1e3);
  m.rkorr = {correction_mm.x(), correction_mm.y(), correction_mm.z(), 0.0, 0.0, 0.0};
  m.ipoc = ipoc_;
  std::array<char, kRsiMaxMessage> text{};
  const std::size_t n = encode(m, text, std::string_view(sen_type_.data(), sen_type_size_));
  if (n == 0) return -1;
  // at the source of the message answered
  socket_.send_to(std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(text.data()), n), answer_to_);
  pending_ = false;
  return monotonic_ns() - arrival_ns_;
}

}  // namespace grindforce::runtime

#pragma once
//! \file link.hpp
//! \brief The controller's side of KUKA RSI: the answer to each robot message, and KUKA's A, B, C angles.

#include <Eigen/Geometry>
#include <array>
#include <cstdint>

#include "grindforce/runtime/config.hpp"
#include "grindforce/runtime/protocols/kuka_rsi/codec.hpp"
#include "grindforce/runtime/robot_link.hpp"
#include "grindforce/runtime/udp.hpp"

namespace grindforce::runtime {

//! KUKA RSI XML: answers each robot message with a correction along `axis`.
class KukaRsiRobotLink final : public RobotLink {
 public:
  //! Takes the bound socket, the robot's link config (its address, `rsi_source_port`, `rsi_axis`
  //! the pressing direction in RSI's frame, `rsi_sen_type`) and the 1-D coordinate of the start pose [m].
  KukaRsiRobotLink(UdpSocket socket, const RobotLinkConfig& config, double x_reference);
  bool poll(RobotFeedback& out) noexcept override;
  std::int64_t send(const RobotCommand& command) noexcept override;

 private:
  UdpSocket socket_;
  PeerFilter robot_{};
  sockaddr_in answer_to_{};
  std::array<char, kRsiMaxSenType> sen_type_{};
  std::size_t sen_type_size_{0};
  Eigen::Vector3d axis_{0.0, 0.0, -1.0};
  double x_reference_{0.0};
  bool have_start_{false};
  Eigen::Vector3d start_mm_{Eigen::Vector3d::Zero()};
  bool pending_{false};
  std::uint64_t ipoc_{0};
  std::int64_t arrival_ns_{0};
};

//! KUKA's A, B, C [deg] as a rotation: Rz(A) Ry(B) Rx(C).
Eigen::Quaterniond kuka_abc_to_quaternion(double a_deg, double b_deg, double c_deg) noexcept;
//! A rotation as KUKA's A, B, C [deg] (B in [-90, 90]).
Eigen::Vector3d quaternion_to_kuka_abc(const Eigen::Quaterniond& q) noexcept;

}  // namespace grindforce::runtime

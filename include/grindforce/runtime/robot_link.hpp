#pragma once
//! \file robot_link.hpp
//! \brief The position-controlled robot as the runtime sees it: the interface each protocol's robot
//! link (protocols/<name>/link.hpp) implements, owning its socket and taking datagrams from the
//! configured robot only. poll() and send() are real-time safe: no allocation, no lock, no blocking call.

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <memory>

#include "grindforce/runtime/config.hpp"
#include "grindforce/runtime/link.hpp"
#include "grindforce/runtime/udp.hpp"

namespace grindforce::runtime {

//! What the robot last reported.
struct RobotFeedback {
  double x_measured{0.0};                             //!< position along the force axis, pressing-positive [m]
  bool pose_valid{false};                             //!< position and sensor_orientation hold the robot's pose
  Eigen::Vector3d position{Eigen::Vector3d::Zero()};  //!< TCP position in the base frame [m]
  Eigen::Quaterniond sensor_orientation{Eigen::Quaterniond::Identity()};  //!< F/T sensor in the base frame
  bool contact_valid{false};      //!< f_contact holds the true contact force (simulated hardware only)
  double f_contact{0.0};          //!< true contact force [N]
  bool error{false};              //!< the robot reported an error (grindforce: a nonzero status)
  std::int64_t latency_ns{-1};    //!< grindforce: the round trip of the command this state echoes [ns]; -1 none
  std::uint32_t late_answers{0};  //!< kuka-rsi: the robot's `Delay` count
};

//! One command to the robot.
struct RobotCommand {
  double x_command{0.0};                              //!< position along the force axis, pressing-positive [m]
  bool pose{false};                                   //!< send the full pose below (CommandMode::pose)
  Eigen::Vector3d position{Eigen::Vector3d::Zero()};  //!< TCP position in the base frame [m]
  Eigen::Quaterniond orientation{Eigen::Quaterniond::Identity()};  //!< TCP orientation in the base frame
};

//! The robot side of the loop (the counts' lost and late are the robot's records).
class RobotLink : public Link {
 public:
  //! Closes the socket.
  virtual ~RobotLink() = default;
  //! Takes every waiting datagram; true when the robot reported since the last poll (then `out`
  //! holds the newest report).
  virtual bool poll(RobotFeedback& out) noexcept = 0;
  //! Sends the command (kuka-rsi: only as the answer to a robot message not yet answered).
  //! Returns the latency this send completes [ns] (kuka-rsi: from the poll that took the message
  //! to this answer), or -1.
  virtual std::int64_t send(const RobotCommand& command) noexcept = 0;
};

//! The adapter `config.protocol` names, on a socket bound to `config.local`; `x_reference` is the
//! 1-D coordinate of the start (kuka-rsi). Throws on a bind failure.
std::unique_ptr<RobotLink> make_robot_link(const RobotLinkConfig& config, double x_reference);
//! The adapter `config.protocol` names, on `socket` (already bound), talking to `config.remote`.
std::unique_ptr<RobotLink> make_robot_link(const RobotLinkConfig& config, double x_reference, UdpSocket socket);

}  // namespace grindforce::runtime

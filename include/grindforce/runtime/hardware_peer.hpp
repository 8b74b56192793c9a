#pragma once
//! \file hardware_peer.hpp
//! \brief The hardware's side of a protocol, as the sim-server plays it: the peers' bases. Each
//! cycle the sim-server hands a peer a PlantSample and takes the PlantCommand it decoded; each
//! protocol's peer is in protocols/<name>/peer.hpp (docs/runtime.md). Every call in the loop is
//! real-time safe: no allocation, no lock, no blocking call.

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <string>

#include "grindforce/runtime/config.hpp"
#include "grindforce/runtime/udp.hpp"

namespace grindforce::runtime {

//! What the simulated hardware measures after a sample.
struct PlantSample {
  std::array<double, 6> wrench{};                     //!< the sensor's raw reading in {S}: fx fy fz [N], tx ty tz [N*m]
  Eigen::Vector3d position{Eigen::Vector3d::Zero()};  //!< TCP position in the base frame [m]
  Eigen::Quaterniond sensor_orientation{Eigen::Quaterniond::Identity()};  //!< {S} in the base frame
  double x_measured{0.0};  //!< position along the force axis, pressing-positive, 0 on the surface path [m]
  double f_contact{0.0};   //!< the true contact force [N]
};

//! What the controller last commanded.
struct PlantCommand {
  double x_command{0.0};                                           //!< position along the force axis [m]
  bool pose{false};                                                //!< the pose below was commanded
  Eigen::Vector3d position{Eigen::Vector3d::Zero()};               //!< TCP position [m]
  Eigen::Quaterniond orientation{Eigen::Quaterniond::Identity()};  //!< TCP orientation
};

//! What every peer has: its socket, the controller's address, the datagrams it dropped.
class HardwarePeer {
 public:
  //! Closes the socket.
  virtual ~HardwarePeer() = default;
  //! Datagrams dropped: from other sources, malformed, too long, or answers that came too late.
  std::uint64_t dropped() const noexcept { return dropped_; }
  //! The port the peer listens on.
  std::uint16_t port() const noexcept { return socket_.local_port(); }

 protected:
  //! Takes the bound socket and the controller's address.
  HardwarePeer(UdpSocket socket, const sockaddr_in& controller) : socket_(std::move(socket)), controller_(controller) {}
  //! `connect()`s the socket to the controller, so the kernel drops datagrams from anyone else before
  //! they take room in the socket's buffer; for a peer that talks to the configured controller only
  //! (not a Net F/T, which answers whoever asks). A wildcard controller address (0.0.0.0) is not
  //! connected: its datagrams come from the interface's own address, which a connect would refuse.
  void connect_to_controller();
  UdpSocket socket_;          //!< the peer's socket
  sockaddr_in controller_{};  //!< where the controller listens
  std::uint64_t dropped_{0};  //!< datagrams dropped
};

//! A force sensor's side of a protocol.
class SensorPeer : public HardwarePeer {
 public:
  //! Takes the controller's requests, then publishes what the sensor reads in `sample` (sample `k`).
  virtual void serve(std::uint64_t k, const PlantSample& sample) noexcept = 0;

 protected:
  using HardwarePeer::HardwarePeer;
};

//! A robot's side of a protocol.
class RobotPeer : public HardwarePeer {
 public:
  //! Takes the controller's datagrams; returns how many newer commands were applied, the newest
  //! left in `command` (each answered with `sample` where the protocol answers commands).
  virtual std::uint32_t take_commands(const PlantSample& sample, PlantCommand& command) noexcept = 0;
  //! The robot's own message of sample `k` (a protocol where the robot speaks first); else nothing.
  virtual void publish(std::uint64_t k, const PlantSample& sample) noexcept {
    static_cast<void>(k);
    static_cast<void>(sample);
  }
  //! The protocol's own counts for the sim-server's closing line (", 3 late answers"); empty: none.
  virtual std::string summary() const { return {}; }

 protected:
  using HardwarePeer::HardwarePeer;
};

}  // namespace grindforce::runtime

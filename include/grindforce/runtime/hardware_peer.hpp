#pragma once
//! \file hardware_peer.hpp
//! \brief The hardware's side of each protocol: a sensor or robot as it answers the controller.
//!
//! A peer speaks one protocol on its own socket (the config's `sensor.remote` or `robot.remote`) to
//! the controller at `sensor.local` / `robot.local`, and knows nothing of what it measures: each
//! cycle the sim-server hands it a PlantSample and takes the PlantCommand it decoded. Peers:
//! - GrindforceSensorPeer pushes one wrench record per sample;
//! - AtiRdtSensorPeer streams records in counts while streaming is requested (start, stop, bias),
//!   taking requests from any source and streaming to the source of the last start request, as a
//!   Net F/T answers clients that ask from ephemeral ports;
//! - GrindforceRobotPeer applies the newest axis or pose command and answers each with the state;
//! - KukaRsiRobotPeer sends `<Rob>` every `sim_server.rsi_cycle_ms`, applies an answer's RKorr
//!   along `robot.rsi_axis` when it echoes the IPOC in time, counts late answers in `Delay`, and
//!   stops after `sim_server.rsi_timeout_count` late ones in a row. It does not simulate axis
//!   corrections: an answer's `<AK>` is counted (ak_ignored()) and never applied.
//! Every call in the loop is real-time safe: no allocation, no lock, no blocking call.

#include <Eigen/Geometry>
#include <array>
#include <cstdint>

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
  //! Answers that came late (or never): kuka-rsi; 0 for a robot that waits for commands.
  std::uint64_t late() const noexcept { return late_; }
  //! The robot stopped for late answers (kuka-rsi).
  bool stopped() const noexcept { return stopped_; }
  //! Answers whose axis corrections (`<AK>`, kuka-rsi) were ignored: the simulated robot applies RKorr only.
  std::uint64_t ak_ignored() const noexcept { return ak_ignored_; }

 protected:
  using HardwarePeer::HardwarePeer;
  std::uint64_t late_{0};        //!< late answers
  bool stopped_{false};          //!< stopped for late answers
  std::uint64_t ak_ignored_{0};  //!< answers with axis corrections, not applied
};

//! The grindforce wrench stream: one 72-byte record pushed per sample.
class GrindforceSensorPeer final : public SensorPeer {
 public:
  //! Takes the bound socket and the controller's address, and connects the socket to it.
  GrindforceSensorPeer(UdpSocket socket, const sockaddr_in& controller) : SensorPeer(std::move(socket), controller) {
    connect_to_controller();
  }
  void serve(std::uint64_t k, const PlantSample& sample) noexcept override;

 private:
  std::uint32_t sequence_{0};
};

//! ATI Net F/T over RDT: records in counts while streaming is requested.
class AtiRdtSensorPeer final : public SensorPeer {
 public:
  //! Takes the bound socket, the controller's address and the counts per N and per N*m.
  AtiRdtSensorPeer(UdpSocket socket, const sockaddr_in& controller, double counts_per_force, double counts_per_torque)
      : SensorPeer(std::move(socket), controller),
        counts_per_force_(counts_per_force),
        counts_per_torque_(counts_per_torque) {}
  void serve(std::uint64_t k, const PlantSample& sample) noexcept override;

 private:
  double counts_per_force_{1e6};
  double counts_per_torque_{1e6};
  std::uint32_t sequence_{0};
  bool streaming_{false};
  std::uint32_t remaining_{0};  // records left to send; 0 while streaming: forever
  std::array<double, 6> bias_{};
  sockaddr_in client_{controller_};  // the source of the last start request
};

//! grindforce position commands, each answered with the robot's state.
class GrindforceRobotPeer final : public RobotPeer {
 public:
  //! Takes the bound socket and the controller's address, and connects the socket to it.
  GrindforceRobotPeer(UdpSocket socket, const sockaddr_in& controller) : RobotPeer(std::move(socket), controller) {
    connect_to_controller();
  }
  std::uint32_t take_commands(const PlantSample& sample, PlantCommand& command) noexcept override;
  //! Until the first command, the robot's state every sample (command sequence and timestamp 0),
  //! so the controller knows where the robot is before it commands anything; then the answer to
  //! the cycle's newest command, with the state after the cycle's step: the position the cycle's
  //! wrench is measured at, as a real robot's report and its sensor's reading are of one instant.
  void publish(std::uint64_t k, const PlantSample& sample) noexcept override;

 private:
  // the state record answering command `sequence` sent at `timestamp_ns`
  void send_state(const PlantSample& sample, std::uint32_t sequence, std::uint64_t timestamp_ns) noexcept;

  bool have_command_{false};
  std::uint32_t last_sequence_{0};
  std::uint32_t state_sequence_{0};
  bool answer_pending_{false};
  std::uint32_t answer_sequence_{0};
  std::uint64_t answer_timestamp_{0};
};

//! A KUKA controller running RSI: it speaks every RSI cycle and takes the answer's RKorr.
class KukaRsiRobotPeer final : public RobotPeer {
 public:
  //! Takes the bound socket, the controller's address (the PC that RSI_EthernetConfig.xml names,
  //! the socket is connected to it), the config (rsi_axis, the RSI cycle, the timeout count), the
  //! sample time [s] and the start position along the force axis [m].
  KukaRsiRobotPeer(UdpSocket socket, const sockaddr_in& controller, const RuntimeConfig& config, double ts,
                   double x_start);
  std::uint32_t take_commands(const PlantSample& sample, PlantCommand& command) noexcept override;
  void publish(std::uint64_t k, const PlantSample& sample) noexcept override;

 private:
  Eigen::Vector3d axis_{0.0, 0.0, -1.0};
  double cycle_ms_{4.0};
  int timeout_count_{10};
  double x_start_{0.0};
  int period_samples_{4};
  std::uint64_t ipoc_{1000000};
  bool waiting_{false};
  int late_in_row_{0};
};

}  // namespace grindforce::runtime

#pragma once
//! \file peer.hpp
//! \brief The hardware's side of the grindforce protocols, as the sim-server plays it.

#include <cstdint>

#include "grindforce/runtime/hardware_peer.hpp"

namespace grindforce::runtime {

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

}  // namespace grindforce::runtime

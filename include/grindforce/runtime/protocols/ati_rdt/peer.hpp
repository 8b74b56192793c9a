#pragma once
//! \file peer.hpp
//! \brief A Net F/T sensor's side of RDT, as the sim-server plays it.

#include <array>
#include <cstdint>

#include "grindforce/runtime/hardware_peer.hpp"

namespace grindforce::runtime {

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

}  // namespace grindforce::runtime

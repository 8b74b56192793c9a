#pragma once
//! \file link.hpp
//! \brief The controller's side of ATI Net F/T RDT.

#include "grindforce/runtime/sensor_link.hpp"
#include "grindforce/runtime/udp.hpp"

namespace grindforce::runtime {

//! ATI Net F/T over RDT (8-byte requests, 36-byte big-endian records in counts, ati_rdt.hpp).
class AtiRdtSensorLink final : public SensorLink {
 public:
  //! Takes the bound socket, the sensor's address and its counts per N and per N*m (both > 0).
  AtiRdtSensorLink(UdpSocket socket, const sockaddr_in& sensor, double counts_per_force, double counts_per_torque);
  //! Sends the start-streaming request (RDT command 2, sample count 0).
  void start() noexcept override;
  //! Sends the stop request (RDT command 0).
  void stop() noexcept override;
  bool poll(WrenchSample& out, std::uint32_t& gap) noexcept override;

 private:
  UdpSocket socket_;
  sockaddr_in sensor_{};
  double counts_per_force_{1e6};
  double counts_per_torque_{1e6};
};

}  // namespace grindforce::runtime

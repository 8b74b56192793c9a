#include "grindforce/runtime/protocols/ati_rdt/link.hpp"

#include <stdexcept>

#include "grindforce/runtime/protocols/ati_rdt/codec.hpp"

namespace grindforce::runtime {

AtiRdtSensorLink::AtiRdtSensorLink(UdpSocket socket, const sockaddr_in& sensor, double counts_per_force,
                                   double counts_per_torque)
    : socket_(std::move(socket)),
      sensor_(sensor),
      counts_per_force_(counts_per_force),
      counts_per_torque_(counts_per_torque) {
  if (!(counts_per_force > 0.0) || !(counts_per_torque > 0.0))
    throw std::invalid_argument("sensor.counts_per_force and counts_per_torque must be > 0");
  // a Net F/T answers from its RDT port to the request's source: only it can reach this socket
  socket_.connect(sensor_);
}

void AtiRdtSensorLink::start() noexcept {
  // stream forever at the sensor's rate
  std::array<std::uint8_t, kRdtRequestSize> bytes{};
  encode(RdtRequest{RdtCommand::start_realtime, 0}, bytes);
  socket_.send_to(bytes, sensor_);
}

void AtiRdtSensorLink::stop() noexcept {
  std::array<std::uint8_t, kRdtRequestSize> bytes{};
  encode(RdtRequest{RdtCommand::stop, 0}, bytes);
  socket_.send_to(bytes, sensor_);
}

bool AtiRdtSensorLink::poll(WrenchSample& out, std::uint32_t& gap) noexcept {
  std::array<std::uint8_t, 256> buffer{};
  DropCounters drops = this->drops();
  bool fresh = false;
  begin_batch();
  receive_from(
      socket_, PeerFilter{sensor_}, buffer, drops, [&](std::span<const std::uint8_t> datagram, const sockaddr_in&) {
        // one RDT record, counts scaled to N and N*m, checked whatever its sequence, used when newest
        RdtRecord r;
        if (decode(datagram, r) != DecodeResult::ok) {
          ++counters_.malformed;
          return;
        }
        const WrenchSample sample{r.rdt_sequence, r.status != 0, rdt_to_wrench(r, counts_per_force_, counts_per_torque_)};
        keep(sample);
        if (!accept(r.rdt_sequence, gap)) return;
        out = sample;
        fresh = true;
      });
  count(drops);
  return fresh;
}

}  // namespace grindforce::runtime

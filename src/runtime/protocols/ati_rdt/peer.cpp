#include "grindforce/runtime/protocols/ati_rdt/peer.hpp"

#include <cmath>
#include <span>

#include "grindforce/runtime/protocols/ati_rdt/codec.hpp"

namespace grindforce::runtime {

void AtiRdtSensorPeer::serve(std::uint64_t k, const PlantSample& sample) noexcept {
  // requests start, stop and bias the stream
  // from anyone, as a Net F/T: stock clients ask from an ephemeral port and are answered there
  std::array<std::uint8_t, 64> buffer{};
  DropCounters drops;
  PeerFilter anyone;
  anyone.any_source = true;
  receive_from(socket_, anyone, buffer, drops, [&](std::span<const std::uint8_t> datagram, const sockaddr_in& from) {
    RdtRequest r;
    if (decode(datagram, r) != DecodeResult::ok) {
      ++dropped_;
      return;
    }
    if (r.command == RdtCommand::stop) streaming_ = false;
    if (r.command == RdtCommand::start_realtime || r.command == RdtCommand::start_buffered) {
      streaming_ = true;
      remaining_ = r.sample_count;
      client_ = from;
    }
    if (r.command == RdtCommand::set_bias) bias_ = sample.wrench;
  });
  dropped_ += drops.foreign + drops.oversize;
  if (!streaming_) return;
  // one record in counts, biased as requested
  std::array<double, 6> biased = sample.wrench;
  for (std::size_t i = 0; i < 6; ++i) biased[i] -= bias_[i];
  RdtRecord record;
  record.rdt_sequence = sequence_++;
  // a reading that cannot be put in counts is a sensor error, as a saturated transducer's
  bool finite = true;
  for (double v : biased) finite = finite && std::isfinite(v);
  record.status = finite ? 0u : 0x80000000u;
  record.ft_sequence = static_cast<std::uint32_t>(k);
  record.counts = rdt_counts(biased, counts_per_force_, counts_per_torque_);
  std::array<std::uint8_t, kRdtRecordSize> bytes{};
  encode(record, bytes);
  socket_.send_to(bytes, client_);
  if (remaining_ > 0 && --remaining_ == 0) streaming_ = false;
}

}  // namespace grindforce::runtime

#include "grindforce/runtime/protocols/ati_rdt/config.hpp"

#include "grindforce/runtime/protocols/ati_rdt/link.hpp"
#include "grindforce/runtime/protocols/ati_rdt/peer.hpp"

namespace grindforce::runtime {
namespace {

// the link and the sensor
std::unique_ptr<SensorLink> make_link(const SensorLinkConfig& c, UdpSocket socket) {
  const AtiRdtSettings& s = c.settings.get<AtiRdtSettings>();
  return std::make_unique<AtiRdtSensorLink>(std::move(socket), c.remote.to_sockaddr(), s.counts_per_force,
                                            s.counts_per_torque);
}
std::unique_ptr<SensorPeer> make_peer(const RuntimeConfig& c, UdpSocket socket) {
  const AtiRdtSettings& s = c.sensor.settings.get<AtiRdtSettings>();
  return std::make_unique<AtiRdtSensorPeer>(std::move(socket), c.sensor.local.to_sockaddr(), s.counts_per_force,
                                            s.counts_per_torque);
}

// `sensor.counts_per_force`, `sensor.counts_per_torque`
void read_config(ConfigSection& sensor, ProtocolSettingsSet& settings) {
  AtiRdtSettings& s = settings.get<AtiRdtSettings>();
  sensor.number("counts_per_force", s.counts_per_force, 1e-6, 1e12);
  sensor.number("counts_per_torque", s.counts_per_torque, 1e-6, 1e12);
}

const SensorProtocolInfo kRow{
    .protocol = SensorProtocol::ati_rdt,
    .name = "ati-rdt",
    .make_link = make_link,
    .make_peer = make_peer,
    .read_config = read_config,
};

}  // namespace

const SensorProtocolInfo& ati_rdt_row() noexcept { return kRow; }

}  // namespace grindforce::runtime

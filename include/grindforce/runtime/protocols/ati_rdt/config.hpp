#pragma once
//! \file config.hpp
//! \brief ATI Net F/T RDT's own config block (`sensor.counts_per_*`) and its row of the protocol
//! table (protocols.hpp), which reads the block.

#include "grindforce/runtime/protocol_settings.hpp"
#include "grindforce/runtime/protocols.hpp"

namespace grindforce::runtime {

//! The link's block, in `SensorLinkConfig::settings` (the sensor's configuration).
struct AtiRdtSettings final : SettingsBlock<AtiRdtSettings> {
  double counts_per_force{1e6};   //!< `sensor.counts_per_force`: counts per N; > 0
  double counts_per_torque{1e6};  //!< `sensor.counts_per_torque`: counts per N*m; > 0
};

//! ATI RDT's row: `ati-rdt`.
const SensorProtocolInfo& ati_rdt_row() noexcept;

}  // namespace grindforce::runtime

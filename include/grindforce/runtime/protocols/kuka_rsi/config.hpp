#pragma once
//! \file config.hpp
//! \brief KUKA RSI's own config block (`robot.rsi_*` for the link, `sim_server.rsi_*` for the
//! simulated robot) and its row of the protocol table (protocols.hpp), which reads the block.

#include <Eigen/Core>
#include <cstdint>
#include <string>

#include "grindforce/runtime/protocol_settings.hpp"
#include "grindforce/runtime/protocols.hpp"

namespace grindforce::runtime {

//! The link's block, in `RobotLinkConfig::settings` (keys `robot.rsi_*`).
struct KukaRsiSettings final : SettingsBlock<KukaRsiSettings> {
  Eigen::Vector3d axis{0.0, 0.0, -1.0};  //!< `robot.rsi_axis`: the pressing direction in the RKorr/RIst frame (unit)
  std::uint16_t source_port{0};          //!< `robot.rsi_source_port`: the robot's source port, 0..65535; 0: any
  std::string sen_type{"ImFree"};        //!< `robot.rsi_sen_type`: the answer's `<Sen Type>`, the robot's SENTYPE
};

//! The simulated robot's block, in `SimServerConfig::settings` (keys `sim_server.rsi_*`).
struct KukaRsiSimSettings final : SettingsBlock<KukaRsiSimSettings> {
  double cycle_ms{4.0};   //!< `sim_server.rsi_cycle_ms`: the robot's send period [ms]; 4 or 12, as KUKA's two modes
  int timeout_count{10};  //!< `sim_server.rsi_timeout_count`: consecutive late answers that stop the robot; >= 1
};

//! KUKA RSI's row: `kuka-rsi`, the robot speaking first, axis commands only.
const RobotProtocolInfo& kuka_rsi_row() noexcept;

}  // namespace grindforce::runtime

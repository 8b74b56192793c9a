#pragma once
//! \file peer.hpp
//! \brief A KUKA controller's side of RSI, as the sim-server plays it.

#include <Eigen/Geometry>
#include <cstdint>
#include <string>

#include "grindforce/runtime/config.hpp"
#include "grindforce/runtime/hardware_peer.hpp"

namespace grindforce::runtime {

//! What the simulated KUKA robot counts of the controller's answers.
struct KukaRsiDiagnostics {
  std::uint64_t late{0};        //!< answers that came late (or never), the messages' `Delay`
  bool stopped{false};          //!< stopped after `sim_server.rsi_timeout_count` late answers in a row
  std::uint64_t ak_ignored{0};  //!< answers with axis corrections (`<AK>`), never applied: RKorr only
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
  //! ", N answers carried AK axis corrections (ignored), M late answers (the robot stopped)", the parts that apply.
  std::string summary() const override;
  //! The counts so far.
  const KukaRsiDiagnostics& diagnostics() const noexcept { return diagnostics_; }

 private:
  Eigen::Vector3d axis_{0.0, 0.0, -1.0};
  double cycle_ms_{4.0};
  int timeout_count_{10};
  double x_start_{0.0};
  int period_samples_{4};
  std::uint64_t ipoc_{1000000};
  bool waiting_{false};
  int late_in_row_{0};
  KukaRsiDiagnostics diagnostics_{};
};

//! The counts of `peer`, a KukaRsiRobotPeer (else throws std::bad_cast).
const KukaRsiDiagnostics& kuka_rsi_diagnostics(const RobotPeer& peer);

}  // namespace grindforce::runtime

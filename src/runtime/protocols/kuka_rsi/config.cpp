#include "grindforce/runtime/protocols/kuka_rsi/config.hpp"

#include <fmt/format.h>

#include <cmath>
#include <string>
#include <vector>

#include "grindforce/runtime/protocols/kuka_rsi/codec.hpp"
#include "grindforce/runtime/protocols/kuka_rsi/link.hpp"
#include "grindforce/runtime/protocols/kuka_rsi/peer.hpp"

namespace grindforce::runtime {
namespace {

// the link and the robot
std::unique_ptr<RobotLink> make_link(const RobotLinkConfig& c, double x_reference, UdpSocket socket) {
  return std::make_unique<KukaRsiRobotLink>(std::move(socket), c, x_reference);
}
std::unique_ptr<RobotPeer> make_peer(const RuntimeConfig& c, double ts, double x_start, UdpSocket socket) {
  return std::make_unique<KukaRsiRobotPeer>(std::move(socket), c.robot.local.to_sockaddr(), c, ts, x_start);
}

// `robot.rsi_axis`, `robot.rsi_source_port`, `robot.rsi_sen_type`
void read_config(ConfigSection& robot, ProtocolSettingsSet& settings) {
  KukaRsiSettings& s = settings.get<KukaRsiSettings>();
  std::vector<double> axis{s.axis.x(), s.axis.y(), s.axis.z()};
  robot.read("rsi_axis", axis);
  if (axis.size() != 3) robot.fail("rsi_axis", fmt::format("has {} elements, needs 3", axis.size()));
  s.axis = Eigen::Vector3d(axis[0], axis[1], axis[2]);
  if (!s.axis.allFinite() || std::abs(s.axis.norm() - 1.0) > 1e-6)
    robot.fail("rsi_axis", fmt::format("[{}] is not a unit vector", fmt::join(axis, ", ")));
  int source_port = s.source_port;
  robot.read("rsi_source_port", source_port);
  if (source_port < 0 || source_port > 65535)
    robot.fail("rsi_source_port", fmt::format("{} is outside [0, 65535] (0: any port)", source_port));
  s.source_port = static_cast<std::uint16_t>(source_port);
  robot.read("rsi_sen_type", s.sen_type);
  if (!valid_rsi_sen_type(s.sen_type))
    robot.fail("rsi_sen_type", fmt::format("'{}' is not an XML name of 1 to {} characters (the SENTYPE of the "
                                           "robot's RSI configuration, e.g. ImFree)",
                                           s.sen_type, kRsiMaxSenType));
}

// `sim_server.rsi_cycle_ms`, `sim_server.rsi_timeout_count`
void read_server_config(ConfigSection& srv, ProtocolSettingsSet& settings) {
  KukaRsiSimSettings& s = settings.get<KukaRsiSimSettings>();
  srv.read("rsi_cycle_ms", s.cycle_ms);
  if (s.cycle_ms != 4.0 && s.cycle_ms != 12.0)
    srv.fail("rsi_cycle_ms", fmt::format("{} is not 4 or 12 (KUKA RSI's two cycles)", s.cycle_ms));
  srv.read("rsi_timeout_count", s.timeout_count);
  if (s.timeout_count < 1 || s.timeout_count > 10000)
    srv.fail("rsi_timeout_count", fmt::format("{} is outside [1, 10000]", s.timeout_count));
}

// the robot's address and the port it sends from
std::string describe_remote(const RobotLinkConfig& c) {
  const std::uint16_t port = c.settings.get<KukaRsiSettings>().source_port;
  return fmt::format("{} (port {})", c.remote.address, port == 0 ? std::string("any") : std::to_string(port));
}

const RobotProtocolInfo kRow{
    .protocol = RobotProtocol::kuka_rsi,
    .name = "kuka-rsi",
    .pose_commands = false,
    .pose_refusal = "it takes a correction along rsi_axis",
    .speaks_first = true,
    .make_link = make_link,
    .make_peer = make_peer,
    .read_config = read_config,
    .read_server_config = read_server_config,
    .describe_remote = describe_remote,
    .sim_note = "the simulated RSI robot applies RKorr along rsi_axis only; AK (axis corrections) are ignored",
};

}  // namespace

const RobotProtocolInfo& kuka_rsi_row() noexcept { return kRow; }

}  // namespace grindforce::runtime

#include "runtime/echo_robot/echo_robot.hpp"

#include <fmt/format.h>

#include <array>
#include <cstring>
#include <memory>

namespace grindforce::test {
namespace {

using namespace runtime;

// one record: a sequence and a position [m]
constexpr std::size_t kEchoSize = 16;
struct EchoRecord {
  std::uint64_t sequence{0};
  double x{0.0};
};
void encode(const EchoRecord& r, std::array<std::uint8_t, kEchoSize>& out) noexcept {
  std::memcpy(out.data(), &r.sequence, 8);
  std::memcpy(out.data() + 8, &r.x, 8);
}
bool decode(std::span<const std::uint8_t> bytes, EchoRecord& r) noexcept {
  if (bytes.size() != kEchoSize) return false;
  std::memcpy(&r.sequence, bytes.data(), 8);
  std::memcpy(&r.x, bytes.data() + 8, 8);
  return true;
}

// the controller's side: a command every cycle, the newest report taken
class EchoLink final : public RobotLink {
 public:
  EchoLink(UdpSocket socket, const sockaddr_in& robot) : socket_(std::move(socket)), robot_(robot) {
    socket_.connect(robot_);
  }
  bool poll(RobotFeedback& out) noexcept override {
    // every waiting report, the newest by sequence kept
    std::array<std::uint8_t, 64> buffer{};
    DropCounters drops = this->drops();
    bool reported = false;
    receive_from(socket_, PeerFilter{robot_}, buffer, drops, [&](std::span<const std::uint8_t> d, const sockaddr_in&) {
      EchoRecord r;
      std::uint32_t gap = 0;
      if (!decode(d, r)) {
        ++counters_.malformed;
        return;
      }
      if (!accept(static_cast<std::uint32_t>(r.sequence), gap)) return;
      out = RobotFeedback{};
      out.x_measured = r.x;
      reported = true;
    });
    count(drops);
    return reported;
  }
  std::int64_t send(const RobotCommand& command) noexcept override {
    // the position along the force axis
    std::array<std::uint8_t, kEchoSize> bytes{};
    encode({sequence_++, command.x_command}, bytes);
    socket_.send_to(bytes, robot_);
    return -1;
  }

 private:
  UdpSocket socket_;
  sockaddr_in robot_{};
  std::uint64_t sequence_{0};
};

// the robot's side: the newest command applied, a report every `period` samples
class EchoPeer final : public RobotPeer {
 public:
  EchoPeer(UdpSocket socket, const sockaddr_in& controller, int period)
      : RobotPeer(std::move(socket), controller), period_(static_cast<std::uint64_t>(period)) {
    connect_to_controller();
  }
  std::uint32_t take_commands(const PlantSample&, PlantCommand& command) noexcept override {
    // every waiting command, the last one applied
    std::array<std::uint8_t, 64> buffer{};
    DropCounters drops;
    std::uint32_t applied = 0;
    receive_from(socket_, PeerFilter{controller_}, buffer, drops,
                 [&](std::span<const std::uint8_t> d, const sockaddr_in&) {
                   EchoRecord r;
                   if (!decode(d, r)) {
                     ++dropped_;
                     return;
                   }
                   command.pose = false;
                   command.x_command = r.x;
                   ++applied;
                 });
    dropped_ += drops.foreign + drops.oversize;
    return applied;
  }
  void publish(std::uint64_t k, const PlantSample& sample) noexcept override {
    // the position, every period
    if (k % period_ != 0) return;
    std::array<std::uint8_t, kEchoSize> bytes{};
    encode({sequence_++, sample.x_measured}, bytes);
    socket_.send_to(bytes, controller_);
  }
  std::string summary() const override { return fmt::format(", {} echo reports", sequence_); }

 private:
  std::uint64_t period_{1};
  std::uint64_t sequence_{0};
};

// the row's factories and its hook
std::unique_ptr<RobotLink> make_link(const RobotLinkConfig& c, double, UdpSocket socket) {
  return std::make_unique<EchoLink>(std::move(socket), c.remote.to_sockaddr());
}
std::unique_ptr<RobotPeer> make_peer(const RuntimeConfig& c, double, double, UdpSocket socket) {
  return std::make_unique<EchoPeer>(std::move(socket), c.robot.local.to_sockaddr(),
                                    c.server.settings.get<EchoSimSettings>().period);
}
void read_server_config(ConfigSection& srv, ProtocolSettingsSet& settings) {
  EchoSimSettings& s = settings.get<EchoSimSettings>();
  srv.read("echo_period", s.period);
  if (s.period < 1 || s.period > 100) srv.fail("echo_period", fmt::format("{} is outside [1, 100]", s.period));
}

}  // namespace

RobotProtocol register_echo_robot() {
  // one row: a name, its link and peer, its config hook
  static const RobotProtocol protocol = register_robot_protocol({
      .name = "echo",
      .pose_commands = false,
      .pose_refusal = "it echoes positions only",
      .make_link = make_link,
      .make_peer = make_peer,
      .read_server_config = read_server_config,
  });
  return protocol;
}

}  // namespace grindforce::test

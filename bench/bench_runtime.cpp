// the runtime's per-cycle costs: one loop cycle over loopback UDP, and a raw UDP round trip
#include <benchmark/benchmark.h>

#include <array>

#include "grindforce/runtime/loop.hpp"
#include "grindforce/runtime/protocols/grindforce/codec.hpp"
#include "grindforce/runtime/protocols/grindforce/link.hpp"
#include "grindforce/runtime/protocols/grindforce/peer.hpp"
#include "grindforce/runtime/protocols/kuka_rsi/codec.hpp"
#include "grindforce/simserver/scenario_runtime.hpp"

namespace {

using namespace grindforce::runtime;

// one RuntimeLoop cycle with a wrench waiting: receive, decode, control, supervise, encode, send
void BM_RuntimeCycle(benchmark::State& state) {
  RuntimeConfig c;
  c.realtime = false;
  c.duration = 1.0;
  c.safety.displacement_limit = 1e3;
  c.safety.displacement_rate_limit = 1e3;
  c.safety.command_rate_limit = 1e3;
  const auto scenario = grindforce::sim::load_scenario("paper-6.1-flat");
  UdpSocket server(Endpoint{"127.0.0.1", 0});
  UdpSocket sensor(Endpoint{"127.0.0.1", 0});
  UdpSocket robot(Endpoint{"127.0.0.1", 0});
  const sockaddr_in to = Endpoint{"127.0.0.1", sensor.local_port()}.to_sockaddr();
  const sockaddr_in peer = Endpoint{"127.0.0.1", server.local_port()}.to_sockaddr();
  RuntimeLoop loop(c, grindforce::simserver::runtime_params(scenario, c.controller),
                   std::make_unique<GrindforceSensorLink>(std::move(sensor), peer),
                   std::make_unique<GrindforceRobotLink>(std::move(robot), peer));
  std::array<std::uint8_t, kWrenchSize> bytes{};
  std::array<std::uint8_t, 256> sink{};
  sockaddr_in from{};
  WrenchPacket w;
  for (auto _ : state) {
    w.sequence++;
    w.wrench[2] = -5.0;
    encode(w, bytes);
    server.send_to(bytes, to);
    loop.cycle(monotonic_ns());
    while (server.receive(sink, from) >= 0) {
    }
  }
}
BENCHMARK(BM_RuntimeCycle);

// a command out and a state back between two loopback sockets, encode and decode included
void BM_UdpLoopbackRoundTrip(benchmark::State& state) {
  UdpSocket a(Endpoint{"127.0.0.1", 0});
  UdpSocket b(Endpoint{"127.0.0.1", 0});
  const sockaddr_in to_a = Endpoint{"127.0.0.1", a.local_port()}.to_sockaddr();
  const sockaddr_in to_b = Endpoint{"127.0.0.1", b.local_port()}.to_sockaddr();
  std::array<std::uint8_t, kCommandSize> command{};
  std::array<std::uint8_t, kStateSize> reply{};
  std::array<std::uint8_t, 256> buffer{};
  sockaddr_in from{};
  CommandPacket c;
  RobotStatePacket s;
  for (auto _ : state) {
    c.sequence++;
    encode(c, command);
    a.send_to(command, to_b);
    long n;
    while ((n = b.receive(buffer, from)) < 0) {
    }
    decode(std::span<const std::uint8_t>(buffer.data(), static_cast<std::size_t>(n)), c);
    s.command_sequence = c.sequence;
    encode(s, reply);
    b.send_to(reply, to_a);
    while ((n = a.receive(buffer, from)) < 0) {
    }
    benchmark::DoNotOptimize(decode(std::span<const std::uint8_t>(buffer.data(), static_cast<std::size_t>(n)), s));
  }
}
BENCHMARK(BM_UdpLoopbackRoundTrip);

// a KUKA RSI exchange as the runtime does it: decode the robot's message (as an RSI controller
// writes it, with its RIst, AIPos, Delay and IPOC), encode the correction answering it
void BM_RsiAnswer(benchmark::State& state) {
  RsiRobotMessage rob;
  rob.rist = {445.0312, -12.5, 890.125, 179.9981, -0.0021, -179.9995};
  rob.aipos = {-1.6071, -89.999, 90.0012, 0.0, 89.9978, -1.6071};
  rob.ipoc = 4208163212u;
  std::array<char, kRsiMaxMessage> text{};
  const std::size_t n = encode(rob, text);
  const std::span<const std::uint8_t> datagram(reinterpret_cast<const std::uint8_t*>(text.data()), n);
  std::array<char, kRsiMaxMessage> answer{};
  for (auto _ : state) {
    RsiRobotMessage m;
    benchmark::DoNotOptimize(decode(datagram, m));
    RsiSensorMessage sen;
    sen.rkorr[2] = -0.1234;
    sen.ipoc = m.ipoc;
    benchmark::DoNotOptimize(encode(sen, answer));
  }
}
BENCHMARK(BM_RsiAnswer);

}  // namespace

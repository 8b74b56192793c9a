// libFuzzer target: every decoder of the grindforce UDP records, the ATI RDT messages and the KUKA
// RSI XML messages, on any bytes. A decoded binary record must encode back to exactly the input; a
// decoded RSI message must encode and decode to the same values (to the wire's 4 decimals, then
// exactly). Anything else is a crash the fuzzer reports.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <span>

#include "grindforce/runtime/protocols/ati_rdt/codec.hpp"
#include "grindforce/runtime/protocols/grindforce/codec.hpp"
#include "grindforce/runtime/protocols/kuka_rsi/codec.hpp"

namespace {

using namespace grindforce::runtime;

// decodes as record P and, when accepted, checks the round trip
template <std::size_t N, class P>
void check(std::span<const std::uint8_t> bytes) {
  P p;
  if (decode(bytes, p) != DecodeResult::ok) return;
  std::array<std::uint8_t, N> again{};
  encode(p, again);
  if (bytes.size() != N || std::memcmp(again.data(), bytes.data(), N) != 0) std::abort();
}

// the numbers of an RSI robot message
std::array<double, 12> numbers(const RsiRobotMessage& m) {
  std::array<double, 12> v{};
  std::copy(m.rist.begin(), m.rist.end(), v.begin());
  std::copy(m.aipos.begin(), m.aipos.end(), v.begin() + 6);
  return v;
}

// the numbers of an RSI sensor message
std::array<double, 6> numbers(const RsiSensorMessage& m) { return m.rkorr; }

// whether the integers of two RSI robot messages agree
bool same_integers(const RsiRobotMessage& a, const RsiRobotMessage& b) { return a.delay == b.delay && a.ipoc == b.ipoc; }

// whether the integers of two RSI sensor messages agree
bool same_integers(const RsiSensorMessage& a, const RsiSensorMessage& b) { return a.ipoc == b.ipoc; }

// whether every number agrees within `tolerance` (relative beyond 1)
template <class M>
bool near(const M& a, const M& b, double tolerance) {
  const auto x = numbers(a);
  const auto y = numbers(b);
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!(std::abs(x[i] - y[i]) <= tolerance * std::max(1.0, std::abs(x[i])))) return false;
  }
  return same_integers(a, b);
}

// encodes and decodes an RSI message; false when either step fails
template <class M>
bool reencode(const M& m, M& again) {
  std::array<char, kRsiMaxMessage> text{};
  const std::size_t n = encode(m, text);
  return n > 0 && decode(std::span(reinterpret_cast<const std::uint8_t*>(text.data()), n), again) == DecodeResult::ok;
}

// decodes as RSI message M and, when accepted, checks the round trips
template <class M>
void check_rsi(std::span<const std::uint8_t> bytes) {
  M m;
  if (decode(bytes, m) != DecodeResult::ok) return;
  M once;
  if (!reencode(m, once)) {
    // only a value of 100 digits or more can make the message too long to encode
    const auto v = numbers(m);
    if (std::none_of(v.begin(), v.end(), [](double x) { return std::abs(x) >= 1e100; })) std::abort();
    return;
  }
  M twice;
  if (!near(m, once, 0.51e-4) || !reencode(once, twice) || !near(once, twice, 0.0)) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> bytes(data, size);
  peek_magic(bytes);
  check<kWrenchSize, WrenchPacket>(bytes);
  check<kCommandSize, CommandPacket>(bytes);
  check<kPoseSize, PoseCommandPacket>(bytes);
  check<kStateSize, RobotStatePacket>(bytes);
  check<kRdtRequestSize, RdtRequest>(bytes);
  check<kRdtRecordSize, RdtRecord>(bytes);
  check_rsi<RsiRobotMessage>(bytes);
  check_rsi<RsiSensorMessage>(bytes);
  return 0;
}

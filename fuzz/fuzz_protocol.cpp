// libFuzzer target: every decoder of the grindforce UDP records, on any bytes. A decoded record
// must encode back to exactly the input; anything else is a crash the fuzzer reports.
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <span>

#include "grindforce/runtime/protocol.hpp"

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

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> bytes(data, size);
  peek_magic(bytes);
  check<kWrenchSize, WrenchPacket>(bytes);
  check<kCommandSize, CommandPacket>(bytes);
  check<kStateSize, RobotStatePacket>(bytes);
  return 0;
}

#include "grindforce/runtime/protocols/ati_rdt/codec.hpp"

#include <cmath>
#include <limits>

namespace grindforce::runtime {
namespace {

// writes the low `n` bytes of v at `at`, most significant first
void put_be(std::span<std::uint8_t> out, std::size_t at, std::uint32_t v, std::size_t n) noexcept {
  for (std::size_t i = 0; i < n; ++i) out[at + i] = static_cast<std::uint8_t>(v >> (8 * (n - 1 - i)));
}

// reads `n` bytes at `at`, most significant first
std::uint32_t get_be(std::span<const std::uint8_t> in, std::size_t at, std::size_t n) noexcept {
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < n; ++i) v = (v << 8) | in[at + i];
  return v;
}

// whether a wire value names a command of RdtCommand
bool known_command(std::uint32_t c) noexcept {
  switch (static_cast<RdtCommand>(c)) {
    case RdtCommand::stop:
    case RdtCommand::start_realtime:
    case RdtCommand::start_buffered:
    case RdtCommand::set_bias: return true;
  }
  return false;
}

// one value in counts: rounded, saturated, NaN at the negative end of the range
std::int32_t to_counts(double value, double factor) noexcept {
  constexpr double lowest = std::numeric_limits<std::int32_t>::min();
  constexpr double highest = std::numeric_limits<std::int32_t>::max();
  const double c = std::round(value * factor);
  if (std::isnan(c) || c <= lowest) return std::numeric_limits<std::int32_t>::min();
  if (c >= highest) return std::numeric_limits<std::int32_t>::max();
  return static_cast<std::int32_t>(c);
}

}  // namespace

void encode(const RdtRequest& r, std::span<std::uint8_t, kRdtRequestSize> out) noexcept {
  put_be(out, 0, kRdtHeader, 2);
  put_be(out, 2, static_cast<std::uint16_t>(r.command), 2);
  put_be(out, 4, r.sample_count, 4);
}

void encode(const RdtRecord& r, std::span<std::uint8_t, kRdtRecordSize> out) noexcept {
  put_be(out, 0, r.rdt_sequence, 4);
  put_be(out, 4, r.ft_sequence, 4);
  put_be(out, 8, r.status, 4);
  // the six counts as two's complement
  for (std::size_t i = 0; i < 6; ++i) put_be(out, 12 + 4 * i, static_cast<std::uint32_t>(r.counts[i]), 4);
}

DecodeResult decode(std::span<const std::uint8_t> bytes, RdtRequest& out) noexcept {
  if (bytes.size() != kRdtRequestSize) return DecodeResult::wrong_size;
  if (get_be(bytes, 0, 2) != kRdtHeader) return DecodeResult::bad_magic;
  const std::uint32_t command = get_be(bytes, 2, 2);
  if (!known_command(command)) return DecodeResult::bad_field;
  out.command = static_cast<RdtCommand>(command);
  out.sample_count = get_be(bytes, 4, 4);
  return DecodeResult::ok;
}

DecodeResult decode(std::span<const std::uint8_t> bytes, RdtRecord& out) noexcept {
  if (bytes.size() != kRdtRecordSize) return DecodeResult::wrong_size;
  out.rdt_sequence = get_be(bytes, 0, 4);
  out.ft_sequence = get_be(bytes, 4, 4);
  out.status = get_be(bytes, 8, 4);
  // the six counts from two's complement
  for (std::size_t i = 0; i < 6; ++i) out.counts[i] = static_cast<std::int32_t>(get_be(bytes, 12 + 4 * i, 4));
  return DecodeResult::ok;
}

std::array<double, 6> rdt_to_wrench(const RdtRecord& r, double counts_per_force, double counts_per_torque) noexcept {
  std::array<double, 6> w{};
  for (std::size_t i = 0; i < 6; ++i) w[i] = r.counts[i] / (i < 3 ? counts_per_force : counts_per_torque);
  return w;
}

std::array<std::int32_t, 6> rdt_counts(const std::array<double, 6>& wrench, double counts_per_force,
                                       double counts_per_torque) noexcept {
  std::array<std::int32_t, 6> c{};
  for (std::size_t i = 0; i < 6; ++i) c[i] = to_counts(wrench[i], i < 3 ? counts_per_force : counts_per_torque);
  return c;
}

}  // namespace grindforce::runtime

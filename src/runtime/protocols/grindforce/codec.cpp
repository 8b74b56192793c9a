#include "grindforce/runtime/protocols/grindforce/codec.hpp"

#include <bit>
#include <cmath>

namespace grindforce::runtime {
namespace {

// little-endian writer over a fixed span
struct Writer {
  std::span<std::uint8_t> out;
  std::size_t at{0};
  // appends the low `n` bytes of v, least significant first
  void put(std::uint64_t v, std::size_t n) noexcept {
    for (std::size_t i = 0; i < n; ++i) out[at++] = static_cast<std::uint8_t>(v >> (8 * i));
  }
  // appends a 64-bit float by its bits
  void put_double(double v) noexcept { put(std::bit_cast<std::uint64_t>(v), 8); }
  // the common header
  void header(std::uint32_t magic) noexcept {
    put(magic, 4);
    put(kProtocolVersion, 2);
    put(0, 2);
  }
};

// little-endian reader over a span already checked for length
struct Reader {
  std::span<const std::uint8_t> in;
  std::size_t at{0};
  // reads `n` bytes, least significant first
  std::uint64_t get(std::size_t n) noexcept {
    std::uint64_t v = 0;
    for (std::size_t i = 0; i < n; ++i) v |= static_cast<std::uint64_t>(in[at++]) << (8 * i);
    return v;
  }
  // reads a 32-bit field
  std::uint32_t u32() noexcept { return static_cast<std::uint32_t>(get(4)); }
  // reads a 64-bit float
  double f64() noexcept { return std::bit_cast<double>(get(8)); }
  // reads floats into `out`; false when one is non-finite
  template <std::size_t N>
  bool finite(std::array<double, N>& out) noexcept {
    bool ok = true;
    for (double& v : out) {
      v = f64();
      ok = ok && std::isfinite(v);
    }
    return ok;
  }
};

// true when q (w x y z) is a unit quaternion within the records' tolerance
bool unit(const std::array<double, 4>& q) noexcept {
  const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  return std::abs(n - 1.0) <= kQuaternionUnitTolerance;
}

// checks length and the common header, leaving the reader after it
DecodeResult check_header(Reader& r, std::size_t size, std::uint32_t magic) noexcept {
  if (r.in.size() != size) return DecodeResult::wrong_size;
  if (r.u32() != magic) return DecodeResult::bad_magic;
  if (r.get(2) != kProtocolVersion) return DecodeResult::bad_version;
  if (r.get(2) != 0) return DecodeResult::bad_field;
  return DecodeResult::ok;
}

}  // namespace

std::uint32_t peek_magic(std::span<const std::uint8_t> bytes) noexcept {
  if (bytes.size() < 4) return 0;
  Reader r{bytes};
  return r.u32();
}

void encode(const WrenchPacket& p, std::span<std::uint8_t, kWrenchSize> out) noexcept {
  Writer w{out};
  w.header(kWrenchMagic);
  w.put(p.sequence, 4);
  w.put(p.status, 4);
  w.put(p.timestamp_ns, 8);
  for (double v : p.wrench) w.put_double(v);
}

void encode(const CommandPacket& p, std::span<std::uint8_t, kCommandSize> out) noexcept {
  Writer w{out};
  w.header(kCommandMagic);
  w.put(p.sequence, 4);
  w.put(p.mode, 4);
  w.put(p.timestamp_ns, 8);
  w.put_double(p.x_command);
}

void encode(const PoseCommandPacket& p, std::span<std::uint8_t, kPoseSize> out) noexcept {
  Writer w{out};
  w.header(kPoseMagic);
  w.put(p.sequence, 4);
  w.put(1, 4);
  w.put(p.timestamp_ns, 8);
  w.put_double(p.x_command);
  for (double v : p.position) w.put_double(v);
  for (double v : p.orientation) w.put_double(v);
}

void encode(const RobotStatePacket& p, std::span<std::uint8_t, kStateSize> out) noexcept {
  Writer w{out};
  w.header(kStateMagic);
  w.put(p.sequence, 4);
  w.put(p.status, 4);
  w.put(p.timestamp_ns, 8);
  w.put(p.command_sequence, 4);
  w.put(p.content, 4);
  w.put(p.command_timestamp_ns, 8);
  w.put_double(p.x_measured);
  for (double v : p.position) w.put_double(v);
  for (double v : p.sensor_orientation) w.put_double(v);
  w.put_double(p.f_contact);
}

DecodeResult decode(std::span<const std::uint8_t> bytes, WrenchPacket& out) noexcept {
  Reader r{bytes};
  if (const DecodeResult h = check_header(r, kWrenchSize, kWrenchMagic); h != DecodeResult::ok) return h;
  WrenchPacket p;
  p.sequence = r.u32();
  p.status = r.u32();
  p.timestamp_ns = r.get(8);
  for (double& v : p.wrench) {
    v = r.f64();
    if (!std::isfinite(v)) return DecodeResult::non_finite;
  }
  out = p;
  return DecodeResult::ok;
}

DecodeResult decode(std::span<const std::uint8_t> bytes, CommandPacket& out) noexcept {
  Reader r{bytes};
  if (const DecodeResult h = check_header(r, kCommandSize, kCommandMagic); h != DecodeResult::ok) return h;
  CommandPacket p;
  p.sequence = r.u32();
  p.mode = r.u32();
  if (p.mode != 0) return DecodeResult::bad_field;
  p.timestamp_ns = r.get(8);
  p.x_command = r.f64();
  if (!std::isfinite(p.x_command)) return DecodeResult::non_finite;
  out = p;
  return DecodeResult::ok;
}

DecodeResult decode(std::span<const std::uint8_t> bytes, PoseCommandPacket& out) noexcept {
  Reader r{bytes};
  if (const DecodeResult h = check_header(r, kPoseSize, kPoseMagic); h != DecodeResult::ok) return h;
  PoseCommandPacket p;
  p.sequence = r.u32();
  if (r.u32() != 1) return DecodeResult::bad_field;
  p.timestamp_ns = r.get(8);
  p.x_command = r.f64();
  const bool finite = std::isfinite(p.x_command) && r.finite(p.position) && r.finite(p.orientation);
  if (!finite) return DecodeResult::non_finite;
  if (!unit(p.orientation)) return DecodeResult::bad_field;
  out = p;
  return DecodeResult::ok;
}

DecodeResult decode(std::span<const std::uint8_t> bytes, RobotStatePacket& out) noexcept {
  Reader r{bytes};
  if (const DecodeResult h = check_header(r, kStateSize, kStateMagic); h != DecodeResult::ok) return h;
  RobotStatePacket p;
  p.sequence = r.u32();
  p.status = r.u32();
  p.timestamp_ns = r.get(8);
  p.command_sequence = r.u32();
  p.content = r.u32();
  if ((p.content & ~(kStatePoseValid | kStateContactValid)) != 0) return DecodeResult::bad_field;
  p.command_timestamp_ns = r.get(8);
  p.x_measured = r.f64();
  const bool finite = std::isfinite(p.x_measured) && r.finite(p.position) && r.finite(p.sensor_orientation);
  p.f_contact = r.f64();
  if (!finite || !std::isfinite(p.f_contact)) return DecodeResult::non_finite;
  if ((p.content & kStatePoseValid) != 0 && !unit(p.sensor_orientation)) return DecodeResult::bad_field;
  out = p;
  return DecodeResult::ok;
}

}  // namespace grindforce::runtime

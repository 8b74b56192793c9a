// the grindforce UDP records: round trips, and rejection of short, long and malformed input
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

#include "grindforce/core/random.hpp"
#include "grindforce/runtime/protocols/grindforce/codec.hpp"
#include "support/property.hpp"

namespace grindforce::runtime {
namespace {

// a wrench record with every field set
WrenchPacket sample_wrench() {
  WrenchPacket p;
  p.sequence = 0xfffffffeu;
  p.status = 0;
  p.timestamp_ns = 0x0123456789abcdefull;
  p.wrench = {1.5, -2.25, 5.0, 0.125, -0.5, 3e-9};
  return p;
}

// a robot-state record with every field set, the pose and the contact force valid
RobotStatePacket sample_state() {
  RobotStatePacket p;
  p.sequence = 3;
  p.timestamp_ns = 11;
  p.command_sequence = 7;
  p.content = kStatePoseValid | kStateContactValid;
  p.command_timestamp_ns = 99;
  p.x_measured = 0.001;
  p.position = {0.4, -0.05, 0.2};
  p.sensor_orientation = {0.0, 1.0, 0.0, 0.0};
  p.f_contact = 4.75;
  return p;
}

// a pose command with every field set
PoseCommandPacket sample_pose() {
  PoseCommandPacket p;
  p.sequence = 8;
  p.timestamp_ns = 12;
  p.x_command = -0.002;
  p.position = {0.45, 0.0, 0.202};
  p.orientation = {0.0, 0.6, 0.8, 0.0};
  return p;
}

// the encoded bytes of any record
template <std::size_t N, class P>
std::vector<std::uint8_t> bytes_of(const P& p) {
  std::array<std::uint8_t, N> b{};
  encode(p, b);
  return {b.begin(), b.end()};
}

// every record decodes to what was encoded
TEST(Protocol, RoundTrips) {
  const WrenchPacket w = sample_wrench();
  WrenchPacket w2;
  ASSERT_EQ(decode(bytes_of<kWrenchSize>(w), w2), DecodeResult::ok);
  EXPECT_EQ(w2.sequence, w.sequence);
  EXPECT_EQ(w2.timestamp_ns, w.timestamp_ns);
  EXPECT_EQ(w2.wrench, w.wrench);
  CommandPacket c{7, 0, 99, -0.0025};
  CommandPacket c2;
  ASSERT_EQ(decode(bytes_of<kCommandSize>(c), c2), DecodeResult::ok);
  EXPECT_EQ(c2.sequence, 7u);
  EXPECT_EQ(c2.timestamp_ns, 99u);
  EXPECT_EQ(c2.x_command, -0.0025);
  RobotStatePacket s2;
  ASSERT_EQ(decode(bytes_of<kStateSize>(sample_state()), s2), DecodeResult::ok);
  EXPECT_EQ(s2.command_sequence, 7u);
  EXPECT_EQ(s2.content, kStatePoseValid | kStateContactValid);
  EXPECT_EQ(s2.command_timestamp_ns, 99u);
  EXPECT_EQ(s2.x_measured, 0.001);
  EXPECT_EQ(s2.position, sample_state().position);
  EXPECT_EQ(s2.sensor_orientation, sample_state().sensor_orientation);
  EXPECT_EQ(s2.f_contact, 4.75);
  PoseCommandPacket p2;
  ASSERT_EQ(decode(bytes_of<kPoseSize>(sample_pose()), p2), DecodeResult::ok);
  EXPECT_EQ(p2.sequence, 8u);
  EXPECT_EQ(p2.timestamp_ns, 12u);
  EXPECT_EQ(p2.x_command, -0.002);
  EXPECT_EQ(p2.position, sample_pose().position);
  EXPECT_EQ(p2.orientation, sample_pose().orientation);
}

// the pose command and the state put their fields where the documentation says
TEST(Protocol, PoseAndStateLayout) {
  const auto p = bytes_of<kPoseSize>(sample_pose());
  EXPECT_EQ(peek_magic(p), kPoseMagic);
  EXPECT_EQ(p[3], 'P');
  EXPECT_EQ(p[12], 1);  // mode 1
  double qx = 0.0;
  std::memcpy(&qx, p.data() + 64, 8);
  EXPECT_EQ(qx, 0.6);
  const auto s = bytes_of<kStateSize>(sample_state());
  EXPECT_EQ(s[28], kStatePoseValid | kStateContactValid);
  double f = 0.0;
  std::memcpy(&f, s.data() + 104, 8);
  EXPECT_EQ(f, 4.75);
}

// the layout is little-endian with the documented header
TEST(Protocol, LayoutIsLittleEndian) {
  const auto b = bytes_of<kWrenchSize>(sample_wrench());
  EXPECT_EQ(b[0], 'G');
  EXPECT_EQ(b[1], 'F');
  EXPECT_EQ(b[2], 'W');
  EXPECT_EQ(b[3], 'S');
  EXPECT_EQ(b[4], 1);
  EXPECT_EQ(b[5], 0);
  EXPECT_EQ(b[8], 0xfe);
  EXPECT_EQ(b[16], 0xef);
  EXPECT_EQ(peek_magic(b), kWrenchMagic);
}

// every length but the right one is refused, for each record
TEST(Protocol, RejectsShortAndLong) {
  auto w = bytes_of<kWrenchSize>(sample_wrench());
  WrenchPacket out;
  out.sequence = 42;
  for (std::size_t n = 0; n < 200; ++n) {
    std::vector<std::uint8_t> b(w);
    b.resize(n, 0);
    if (n == kWrenchSize) continue;
    EXPECT_EQ(decode(b, out), DecodeResult::wrong_size) << n;
  }
  EXPECT_EQ(out.sequence, 42u);
  auto c = bytes_of<kCommandSize>(CommandPacket{});
  CommandPacket co;
  c.push_back(0);
  EXPECT_EQ(decode(c, co), DecodeResult::wrong_size);
  c.resize(kCommandSize - 1);
  EXPECT_EQ(decode(c, co), DecodeResult::wrong_size);
  auto s = bytes_of<kStateSize>(RobotStatePacket{});
  RobotStatePacket so;
  s.pop_back();
  EXPECT_EQ(decode(s, so), DecodeResult::wrong_size);
  auto p = bytes_of<kPoseSize>(sample_pose());
  PoseCommandPacket po;
  p.push_back(0);
  EXPECT_EQ(decode(p, po), DecodeResult::wrong_size);
  EXPECT_EQ(peek_magic(std::vector<std::uint8_t>{1, 2, 3}), 0u);
}

// wrong magic, version, flags, mode, reserved and non-finite floats are each refused
TEST(Protocol, RejectsMalformedFields) {
  WrenchPacket w;
  auto b = bytes_of<kWrenchSize>(sample_wrench());
  b[0] ^= 1;
  EXPECT_EQ(decode(b, w), DecodeResult::bad_magic);
  b = bytes_of<kWrenchSize>(sample_wrench());
  b[4] = 2;
  EXPECT_EQ(decode(b, w), DecodeResult::bad_version);
  b = bytes_of<kWrenchSize>(sample_wrench());
  b[7] = 1;
  EXPECT_EQ(decode(b, w), DecodeResult::bad_field);
  WrenchPacket nan = sample_wrench();
  nan.wrench[4] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(decode(bytes_of<kWrenchSize>(nan), w), DecodeResult::non_finite);
  CommandPacket c{1, 1, 0, 0.0};
  CommandPacket co;
  EXPECT_EQ(decode(bytes_of<kCommandSize>(c), co), DecodeResult::bad_field);
  c.mode = 0;
  c.x_command = std::numeric_limits<double>::infinity();
  EXPECT_EQ(decode(bytes_of<kCommandSize>(c), co), DecodeResult::non_finite);
  auto s = bytes_of<kStateSize>(RobotStatePacket{});
  RobotStatePacket so;
  s[28] = 4;
  EXPECT_EQ(decode(s, so), DecodeResult::bad_field);
  s[28] = kStatePoseValid;
  EXPECT_EQ(decode(s, so), DecodeResult::ok);
  // a pose that is not a rotation is refused, within the tolerance it is taken
  RobotStatePacket bent = sample_state();
  bent.sensor_orientation = {0.0, 1.0 + 2e-6, 0.0, 0.0};
  EXPECT_EQ(decode(bytes_of<kStateSize>(bent), so), DecodeResult::bad_field);
  bent.sensor_orientation = {0.0, 1.0 + 5e-7, 0.0, 0.0};
  EXPECT_EQ(decode(bytes_of<kStateSize>(bent), so), DecodeResult::ok);
  bent.content = 0;
  bent.sensor_orientation = {0.0, 3.0, 0.0, 0.0};
  EXPECT_EQ(decode(bytes_of<kStateSize>(bent), so), DecodeResult::ok);
  bent.f_contact = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(decode(bytes_of<kStateSize>(bent), so), DecodeResult::non_finite);
  PoseCommandPacket pose = sample_pose();
  PoseCommandPacket po;
  pose.orientation = {0.5, 0.5, 0.5, 0.4};
  EXPECT_EQ(decode(bytes_of<kPoseSize>(pose), po), DecodeResult::bad_field);
  pose = sample_pose();
  pose.position[1] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(decode(bytes_of<kPoseSize>(pose), po), DecodeResult::non_finite);
  auto pb = bytes_of<kPoseSize>(sample_pose());
  pb[12] = 0;
  EXPECT_EQ(decode(pb, po), DecodeResult::bad_field);
  // a record of one kind is not one of another kind, even at the right length
  auto wc = bytes_of<kCommandSize>(CommandPacket{});
  wc.resize(kWrenchSize, 0);
  EXPECT_EQ(decode(wc, w), DecodeResult::bad_magic);
}

// property: random bytes and random mutations of valid records never crash a decoder, and anything
// accepted encodes back to exactly the same bytes (fixed seed)
TEST(Protocol, RandomBytesProperty) {
  RandomEngine rng(20261213);
  const auto next = [&](std::uint64_t n) { return rng() % n; };
  std::size_t accepted = 0, mutated_rejected = 0;
  const int cases = grindforce::test::property_cases(200000);
  for (int i = 0; i < cases; ++i) {
    // half pure garbage of any length, half a valid record with a few bytes changed
    std::vector<std::uint8_t> b;
    const auto kind = next(4);
    if (i % 2 == 0) {
      b.resize(next(200));
      for (auto& x : b) x = static_cast<std::uint8_t>(next(256));
    } else {
      b = kind == 0   ? bytes_of<kWrenchSize>(sample_wrench())
          : kind == 1 ? bytes_of<kCommandSize>(CommandPacket{5, 0, 6, 0.5})
          : kind == 2 ? bytes_of<kStateSize>(sample_state())
                      : bytes_of<kPoseSize>(sample_pose());
      for (auto m = next(3) + 1; m > 0; --m) b[next(b.size())] = static_cast<std::uint8_t>(next(256));
    }
    WrenchPacket w;
    CommandPacket c;
    RobotStatePacket s;
    PoseCommandPacket p;
    if (decode(b, p) == DecodeResult::ok) {
      ++accepted;
      EXPECT_EQ(bytes_of<kPoseSize>(p), b);
    }
    if (decode(b, w) == DecodeResult::ok) {
      ++accepted;
      EXPECT_EQ(bytes_of<kWrenchSize>(w), b);
    } else if (i % 2 == 1 && kind == 0) {
      ++mutated_rejected;
    }
    if (decode(b, c) == DecodeResult::ok) {
      ++accepted;
      EXPECT_EQ(bytes_of<kCommandSize>(c), b);
    }
    if (decode(b, s) == DecodeResult::ok) {
      ++accepted;
      EXPECT_EQ(bytes_of<kStateSize>(s), b);
    }
  }
  // mutations of the payload are accepted (they are valid records), of the header are not
  EXPECT_GT(accepted, static_cast<std::size_t>(cases / 200));
  EXPECT_GT(mutated_rejected, static_cast<std::size_t>(cases / 200));
}

}  // namespace
}  // namespace grindforce::runtime

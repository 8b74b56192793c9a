// the ATI Net F/T RDT codec: byte-exact big-endian layouts, round trips, every rejection, the
// counts conversion, and random and mutated datagrams (fixed seed)
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "grindforce/core/random.hpp"
#include "grindforce/runtime/protocols/ati_rdt/codec.hpp"
#include "support/property.hpp"

namespace grindforce::runtime {
namespace {

constexpr std::int32_t kMin = std::numeric_limits<std::int32_t>::min();
constexpr std::int32_t kMax = std::numeric_limits<std::int32_t>::max();

// the encoded bytes of a request
std::vector<std::uint8_t> bytes_of(const RdtRequest& r) {
  std::array<std::uint8_t, kRdtRequestSize> b{};
  encode(r, b);
  return {b.begin(), b.end()};
}

// the encoded bytes of a record
std::vector<std::uint8_t> bytes_of(const RdtRecord& r) {
  std::array<std::uint8_t, kRdtRecordSize> b{};
  encode(r, b);
  return {b.begin(), b.end()};
}

// a record with every field set, negative and extreme counts among them
RdtRecord sample_record() {
  RdtRecord r;
  r.rdt_sequence = 0x01020304u;
  r.ft_sequence = 0xa0b0c0d0u;
  r.status = 0x80000001u;
  r.counts = {1, -1, 1000000, kMin, kMax, 0x12345678};
  return r;
}

// the record above, written out by hand
const std::vector<std::uint8_t> kSampleRecordBytes = {
    0x01, 0x02, 0x03, 0x04,  // rdt_sequence
    0xa0, 0xb0, 0xc0, 0xd0,  // ft_sequence
    0x80, 0x00, 0x00, 0x01,  // status
    0x00, 0x00, 0x00, 0x01,  // Fx = 1
    0xff, 0xff, 0xff, 0xff,  // Fy = -1
    0x00, 0x0f, 0x42, 0x40,  // Fz = 1000000
    0x80, 0x00, 0x00, 0x00,  // Tx = INT32_MIN
    0x7f, 0xff, 0xff, 0xff,  // Ty = INT32_MAX
    0x12, 0x34, 0x56, 0x78,  // Tz
};

// requests are big-endian with the header first
TEST(AtiRdt, RequestLayoutIsBigEndian) {
  EXPECT_EQ(bytes_of(RdtRequest{RdtCommand::start_realtime, 10}),
            (std::vector<std::uint8_t>{0x12, 0x34, 0x00, 0x02, 0x00, 0x00, 0x00, 0x0a}));
  EXPECT_EQ(bytes_of(RdtRequest{RdtCommand::set_bias, 0}),
            (std::vector<std::uint8_t>{0x12, 0x34, 0x00, 0x42, 0x00, 0x00, 0x00, 0x00}));
  EXPECT_EQ(bytes_of(RdtRequest{RdtCommand::start_buffered, 0x01020304u}),
            (std::vector<std::uint8_t>{0x12, 0x34, 0x00, 0x03, 0x01, 0x02, 0x03, 0x04}));
  EXPECT_EQ(bytes_of(RdtRequest{RdtCommand::stop, 0}),
            (std::vector<std::uint8_t>{0x12, 0x34, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00}));
}

// records are big-endian, counts in two's complement, both ways
TEST(AtiRdt, RecordLayoutIsBigEndian) {
  EXPECT_EQ(bytes_of(sample_record()), kSampleRecordBytes);
  RdtRecord r;
  ASSERT_EQ(decode(kSampleRecordBytes, r), DecodeResult::ok);
  EXPECT_EQ(r.rdt_sequence, 0x01020304u);
  EXPECT_EQ(r.ft_sequence, 0xa0b0c0d0u);
  EXPECT_EQ(r.status, 0x80000001u);
  EXPECT_EQ(r.counts, sample_record().counts);
}

// a hand-written request decodes to its fields
TEST(AtiRdt, DecodesAHandWrittenRequest) {
  RdtRequest r{RdtCommand::stop, 1};
  ASSERT_EQ(decode(std::vector<std::uint8_t>{0x12, 0x34, 0x00, 0x02, 0x00, 0x00, 0x01, 0x00}, r), DecodeResult::ok);
  EXPECT_EQ(r.command, RdtCommand::start_realtime);
  EXPECT_EQ(r.sample_count, 256u);
}

// every command round-trips; every other command value is refused and leaves `out` alone
TEST(AtiRdt, RequestCommands) {
  for (RdtCommand c : {RdtCommand::stop, RdtCommand::start_realtime, RdtCommand::start_buffered, RdtCommand::set_bias}) {
    RdtRequest r;
    ASSERT_EQ(decode(bytes_of(RdtRequest{c, 7}), r), DecodeResult::ok);
    EXPECT_EQ(r.command, c);
    EXPECT_EQ(r.sample_count, 7u);
  }
  int refused = 0;
  for (std::uint32_t c = 0; c <= 0xffff; ++c) {
    auto b = bytes_of(RdtRequest{RdtCommand::stop, 9});
    b[2] = static_cast<std::uint8_t>(c >> 8);
    b[3] = static_cast<std::uint8_t>(c);
    RdtRequest r{RdtCommand::set_bias, 42};
    const DecodeResult d = decode(b, r);
    if (c == 0 || c == 2 || c == 3 || c == 0x42) {
      EXPECT_EQ(d, DecodeResult::ok) << c;
      continue;
    }
    ++refused;
    EXPECT_EQ(d, DecodeResult::bad_field) << c;
    EXPECT_EQ(r.command, RdtCommand::set_bias);
    EXPECT_EQ(r.sample_count, 42u);
  }
  EXPECT_EQ(refused, 0x10000 - 4);
}

// a header other than 0x1234 is refused, in either byte
TEST(AtiRdt, RequestHeader) {
  auto b = bytes_of(RdtRequest{});
  RdtRequest r;
  EXPECT_EQ(decode(b, r), DecodeResult::ok);
  b[0] = 0x13;
  EXPECT_EQ(decode(b, r), DecodeResult::bad_magic);
  b[0] = 0x12;
  b[1] = 0x35;
  EXPECT_EQ(decode(b, r), DecodeResult::bad_magic);
  // little-endian 0x1234 is not the header
  b[0] = 0x34;
  b[1] = 0x12;
  EXPECT_EQ(decode(b, r), DecodeResult::bad_magic);
}

// every length but the right one is refused, for both messages, and `out` stays as it was
TEST(AtiRdt, RejectsShortAndLong) {
  const auto request = bytes_of(RdtRequest{RdtCommand::start_realtime, 3});
  for (std::size_t n = 0; n < 100; ++n) {
    std::vector<std::uint8_t> b(request);
    b.resize(n, 0);
    RdtRequest q{RdtCommand::stop, 42};
    RdtRecord r;
    r.rdt_sequence = 42;
    EXPECT_EQ(decode(b, q), n == kRdtRequestSize ? DecodeResult::ok : DecodeResult::wrong_size) << n;
    EXPECT_EQ(q.sample_count, n == kRdtRequestSize ? 3u : 42u);
    b = kSampleRecordBytes;
    b.resize(n, 0);
    EXPECT_EQ(decode(b, r), n == kRdtRecordSize ? DecodeResult::ok : DecodeResult::wrong_size) << n;
    EXPECT_EQ(r.rdt_sequence, n == kRdtRecordSize ? 0x01020304u : 42u);
  }
}

// any status is a valid record: the caller decides what a sensor error means
TEST(AtiRdt, AnyStatusIsAValidRecord) {
  for (std::uint32_t status : {0u, 1u, 0x80000000u, 0xffffffffu}) {
    RdtRecord in = sample_record();
    in.status = status;
    RdtRecord out;
    ASSERT_EQ(decode(bytes_of(in), out), DecodeResult::ok);
    EXPECT_EQ(out.status, status);
  }
}

// counts divide by the force factor for Fx Fy Fz and by the torque factor for Tx Ty Tz
TEST(AtiRdt, CountsToWrench) {
  RdtRecord r;
  r.counts = {1500000, -2250000, 5000000, 125, -500, kMin};
  const auto w = rdt_to_wrench(r, 1e6, 1e3);
  EXPECT_EQ(w, (std::array<double, 6>{1.5, -2.25, 5.0, 0.125, -0.5, -2147483.648}));
}

// wrench to counts: rounding to nearest with halves away from zero, negative values
TEST(AtiRdt, WrenchToCountsRounds) {
  EXPECT_EQ(rdt_counts({1.5, -2.25, 5.0, 0.125, -0.5, 0.0}, 1e6, 1e3),
            (std::array<std::int32_t, 6>{1500000, -2250000, 5000000, 125, -500, 0}));
  EXPECT_EQ(rdt_counts({0.4, 0.5, -0.5, -1.6, 1.49, -0.49}, 1.0, 1.0), (std::array<std::int32_t, 6>{0, 1, -1, -2, 1, 0}));
}

// wrench to counts saturates at both ends of the int32 range, exactly at its edges
TEST(AtiRdt, WrenchToCountsSaturates) {
  EXPECT_EQ(rdt_counts({1e10, -1e10, 2147.483647, -2147.483648, 2147.4836474, -2147.4836484}, 1e6, 1e6),
            (std::array<std::int32_t, 6>{kMax, kMin, kMax, kMin, kMax, kMin}));
  EXPECT_EQ(rdt_counts({2147483646.4, -2147483647.4, 2147483647.6, -2147483648.6, 0, 0}, 1.0, 1.0),
            (std::array<std::int32_t, 6>{kMax - 1, kMin + 1, kMax, kMin, 0, 0}));
}

// non-finite values: infinities saturate, NaN is full scale negative, never a plausible zero
TEST(AtiRdt, WrenchToCountsNonFinite) {
  const double inf = std::numeric_limits<double>::infinity();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(rdt_counts({inf, -inf, nan, -nan, 1.0, -1.0}, 1e6, 1e6),
            (std::array<std::int32_t, 6>{kMax, kMin, kMin, kMin, 1000000, -1000000}));
  // a huge value times the factor overflows to inf and saturates too
  EXPECT_EQ(rdt_counts({1e308, -1e308, 0, 0, 0, 0}, 1e6, 1e6)[0], kMax);
  EXPECT_EQ(rdt_counts({1e308, -1e308, 0, 0, 0, 0}, 1e6, 1e6)[1], kMin);
}

// counts -> wrench -> counts gives the same counts for any int32 (fixed seed)
TEST(AtiRdt, CountsRoundTripThroughTheWrench) {
  RandomEngine rng(777);
  for (int i = 0; i < grindforce::test::property_cases(10000); ++i) {
    RdtRecord r;
    for (auto& c : r.counts) c = static_cast<std::int32_t>(static_cast<std::uint32_t>(rng()));
    EXPECT_EQ(rdt_counts(rdt_to_wrench(r, 1e6, 1e6), 1e6, 1e6), r.counts);
    EXPECT_EQ(rdt_counts(rdt_to_wrench(r, 3e5, 7e3), 3e5, 7e3), r.counts);
  }
}

// property: 100,000 random datagrams and mutated messages never crash a decoder; whatever is
// accepted encodes back to exactly the same bytes (fixed seed)
TEST(AtiRdt, RandomBytesProperty) {
  RandomEngine rng(20261214);
  const auto next = [&](std::uint64_t n) { return rng() % n; };
  std::size_t requests = 0, records = 0, mutated_rejected = 0;
  const int cases = grindforce::test::property_cases(100000);
  for (int i = 0; i < cases; ++i) {
    std::vector<std::uint8_t> b;
    if (i % 2 == 0) {
      b.resize(next(48));
      for (auto& x : b) x = static_cast<std::uint8_t>(next(256));
    } else {
      b = i % 4 == 1 ? bytes_of(RdtRequest{RdtCommand::start_realtime, 0}) : kSampleRecordBytes;
      for (auto m = next(3) + 1; m > 0; --m) b[next(b.size())] = static_cast<std::uint8_t>(next(256));
    }
    RdtRequest q;
    RdtRecord r;
    if (decode(b, q) == DecodeResult::ok) {
      ++requests;
      EXPECT_EQ(bytes_of(q), b);
    } else if (i % 4 == 1) {
      ++mutated_rejected;
    }
    if (decode(b, r) == DecodeResult::ok) {
      ++records;
      EXPECT_EQ(bytes_of(r), b);
    }
  }
  // mutated requests: payload changes are accepted, header and command changes are not
  EXPECT_GT(requests, static_cast<std::size_t>(cases / 20));
  EXPECT_GT(mutated_rejected, static_cast<std::size_t>(cases / 20));
  EXPECT_GT(records, static_cast<std::size_t>(cases / 5));
}

}  // namespace
}  // namespace grindforce::runtime

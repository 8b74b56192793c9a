// the SPSC ring: order and completeness across two threads, overflow counted without blocking
#include <gtest/gtest.h>

#include <atomic>
#include <cstdint>
#include <stdexcept>
#include <thread>

#include "grindforce/runtime/spsc_ring.hpp"

namespace grindforce::runtime {
namespace {

// capacity rounds up to a power of two; zero is refused
TEST(SpscRing, Capacity) {
  EXPECT_EQ(SpscRing<int>(5).capacity(), 8u);
  EXPECT_EQ(SpscRing<int>(1).capacity(), 2u);
  EXPECT_THROW(SpscRing<int>(0), std::invalid_argument);
}

// a full ring refuses and counts, an empty one yields nothing, and FIFO order holds
TEST(SpscRing, OverflowIsCountedNotBlocking) {
  SpscRing<int> ring(4);
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(ring.push(i));
  EXPECT_FALSE(ring.push(99));
  EXPECT_FALSE(ring.push(100));
  EXPECT_EQ(ring.overflows(), 2u);
  int v = -1;
  for (int i = 0; i < 4; ++i) {
    ASSERT_TRUE(ring.pop(v));
    EXPECT_EQ(v, i);
  }
  EXPECT_FALSE(ring.pop(v));
  EXPECT_TRUE(ring.push(5));
  ASSERT_TRUE(ring.pop(v));
  EXPECT_EQ(v, 5);
}

// one producer, one consumer: every accepted value arrives once, in order, and accepted plus
// overflowed is everything pushed
TEST(SpscRing, TwoThreadsKeepOrder) {
  struct Item {
    std::uint64_t n{0};
    std::uint64_t check{0};
  };
  SpscRing<Item> ring(256);
  constexpr std::uint64_t kCount = 2000000;
  std::uint64_t accepted = 0;
  std::thread producer([&] {
    for (std::uint64_t i = 0; i < kCount; ++i)
      if (ring.push({i, ~i})) ++accepted;
  });
  std::uint64_t received = 0, last = 0, bad = 0;
  std::atomic<bool> done{false};
  std::thread consumer([&] {
    bool first = true;
    Item it;
    // checks one value: intact and newer than the last
    const auto take = [&] {
      if (it.check != ~it.n || (!first && it.n <= last)) ++bad;
      first = false;
      last = it.n;
      ++received;
    };
    for (;;) {
      if (ring.pop(it)) {
        take();
        continue;
      }
      if (done.load()) {
        while (ring.pop(it)) take();
        return;
      }
      std::this_thread::yield();
    }
  });
  producer.join();
  done.store(true);
  consumer.join();
  EXPECT_EQ(bad, 0u);
  EXPECT_EQ(received, accepted);
  EXPECT_EQ(accepted + ring.overflows(), kCount);
  EXPECT_GT(received, 0u);
}

}  // namespace
}  // namespace grindforce::runtime

// the helper thread: its work runs and is joined, an exception it throws comes back at join(), and
// it starts on another CPU than its creator's, then may use every CPU the process may
#include <gtest/gtest.h>
#include <sched.h>

#include <algorithm>
#include <atomic>
#include <stdexcept>

#include "grindforce/sim/helper_thread.hpp"

namespace grindforce::sim {
namespace {

// the work runs once, join() waits for it, a second join() does nothing; the destructor joins
TEST(HelperThread, RunsTheWorkAndJoins) {
  std::atomic<int> runs{0};
  {
    HelperThread h([&] { runs.fetch_add(1); });
    h.join();
    EXPECT_EQ(runs.load(), 1);
    EXPECT_NO_THROW(h.join());
  }
  {
    const HelperThread unjoined([&] { runs.fetch_add(1); });
  }
  EXPECT_EQ(runs.load(), 2);
}

// an exception of the work is rethrown by join()
TEST(HelperThread, JoinRethrowsTheWorksException) {
  HelperThread h([] { throw std::runtime_error("from the helper"); });
  try {
    h.join();
    FAIL() << "the exception was lost";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "from the helper");
  }
}

// with two CPUs or more allowed, the work starts on another CPU than the creator's (allowing a rare
// migration in the moment between its start and the check: an ordinary thread starts on its
// creator's CPU most times on a 2-core machine), and runs with the process's whole affinity (it is
// not left pinned)
TEST(HelperThread, StartsOnAnotherCpuAndIsNotPinned) {
  cpu_set_t allowed;
  CPU_ZERO(&allowed);
  ASSERT_EQ(::sched_getaffinity(0, sizeof allowed, &allowed), 0);
  if (CPU_COUNT(&allowed) < 2) GTEST_SKIP() << "one CPU allowed";
  int checked = 0;
  int same = 0;
  for (int attempt = 0; attempt < 20; ++attempt) {
    int started_on = -1;
    cpu_set_t during;
    CPU_ZERO(&during);
    const int before = ::sched_getcpu();
    HelperThread h([&] {
      started_on = ::sched_getcpu();
      ::sched_getaffinity(0, sizeof during, &during);
    });
    const int after = ::sched_getcpu();
    h.join();
    EXPECT_TRUE(CPU_EQUAL(&during, &allowed)) << "the helper kept a narrower affinity";
    if (before != after) continue;  // the creator moved while creating it: nothing to compare
    same += started_on == before ? 1 : 0;
    ++checked;
  }
  if (checked < 8) GTEST_SKIP() << "the creator moved while creating the helper in " << 20 - checked << " of 20 trials";
  EXPECT_LE(same, std::max(1, checked / 4)) << same << " of " << checked << " started on the creator's CPU";
}

}  // namespace
}  // namespace grindforce::sim

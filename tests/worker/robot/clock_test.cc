#include "worker/robot/clock.h"

#include <gtest/gtest.h>
#include <pthread.h>
#include <sched.h>
#include <time.h>

#include <cstdint>
#include <thread>

namespace ramone::robot {
namespace {

TEST(Clock, MonotonicNsIsClockMonotonicInNanoseconds) {
  timespec before;
  clock_gettime(CLOCK_MONOTONIC, &before);
  const std::int64_t ns = MonotonicNs();
  timespec after;
  clock_gettime(CLOCK_MONOTONIC, &after);
  const auto to_ns = [](const timespec& t) {
    return static_cast<std::int64_t>(t.tv_sec) * 1000000000 + t.tv_nsec;
  };
  EXPECT_LE(to_ns(before), ns);
  EXPECT_LE(ns, to_ns(after));
  std::int64_t last = MonotonicNs();
  for (int i = 0; i < 1000; ++i) {
    const std::int64_t now = MonotonicNs();
    ASSERT_GE(now, last);
    last = now;
  }
}

// An absolute deadline: never returns before it (however loaded the machine, the sleep can only
// end later), and a deadline in the past returns without sleeping.
TEST(Clock, SleepUntilNsNeverReturnsBeforeTheDeadline) {
  for (const std::int64_t delay_ns : {0LL, 100000LL, 2000000LL}) {
    const std::int64_t deadline = MonotonicNs() + delay_ns;
    SleepUntilNs(deadline);
    EXPECT_GE(MonotonicNs(), deadline) << delay_ns;
  }
  SleepUntilNs(MonotonicNs() - 1000000000);  // a second ago
  SleepUntilNs(0);
}

// Whether the thread may run SCHED_FIFO depends on the process's rights (root without
// CAP_SYS_NICE in a container may not): the result must say what happened to the thread.
TEST(Clock, TryRealtimePrioritySaysWhetherTheThreadIsNowFifo) {
  std::thread t([] {
    int policy_before = -1;
    sched_param before{};
    ASSERT_EQ(pthread_getschedparam(pthread_self(), &policy_before, &before), 0);
    const bool fifo = TryRealtimePriority(10);
    int policy = -1;
    sched_param now{};
    ASSERT_EQ(pthread_getschedparam(pthread_self(), &policy, &now), 0);
    if (fifo) {
      EXPECT_EQ(policy, SCHED_FIFO);
      EXPECT_EQ(now.sched_priority, 10);
    } else {
      EXPECT_EQ(policy, policy_before);
      EXPECT_EQ(now.sched_priority, before.sched_priority);
    }
    EXPECT_FALSE(TryRealtimePriority(0));  // outside 1..99 for SCHED_FIFO
    EXPECT_FALSE(TryRealtimePriority(100));
  });
  t.join();
}

}  // namespace
}  // namespace ramone::robot

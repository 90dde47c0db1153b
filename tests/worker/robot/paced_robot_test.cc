#include "worker/robot/paced_robot.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "control/mock_robot.h"
#include "worker/robot/clock.h"

namespace ramone::robot {
namespace {

// 300 cycles of 1 ms against a mock: absolute deadlines can start a cycle late but never
// early, so 300 cycles take at least 299 periods; the start errors are recorded (reported,
// not asserted: they depend on the machine's load).
TEST(PacedRobotTest, CyclesStartAtAbsoluteDeadlines) {
  control::MockRobot mock(0.001);
  PacedRobot paced(&mock, 1.0, 1000);
  const bool realtime = TryRealtimePriority(80);
  ASSERT_TRUE(paced.Init().ok());
  ASSERT_TRUE(paced.Enable().ok());
  EXPECT_EQ(paced.wall_period_ns(), 1000000);
  control::Sensors s;
  const std::int64_t start = MonotonicNs();
  EXPECT_TRUE(std::isnan(paced.last_start_error_s()));
  for (int i = 0; i < 300; ++i) {
    ASSERT_TRUE(paced.Read(&s).ok());
    ASSERT_TRUE(paced.Write({}).ok());
    // The first cycle starts the clock; every later one's error is the one recorded.
    if (i == 0) {
      EXPECT_TRUE(std::isnan(paced.last_start_error_s()));
    } else {
      ASSERT_EQ(paced.last_start_error_s(), paced.timing().start_error_s.back()) << i;
    }
  }
  const double elapsed = static_cast<double>(MonotonicNs() - start) * 1e-9;
  EXPECT_GE(elapsed, 0.299);
  const CycleTiming& t = paced.timing();
  ASSERT_EQ(t.start_error_s.size(), 299u);
  for (double e : t.start_error_s) EXPECT_GE(e, 0.0);
  std::printf(
      "cycle start error over 299 cycles (%s): median %.1f us, p99 %.1f us, max %.1f "
      "us, %llu overruns\n",
      realtime ? "SCHED_FIFO" : "normal priority", t.Median() * 1e6, t.Percentile(99) * 1e6,
      t.Max() * 1e6, static_cast<unsigned long long>(t.overruns));
}

// A time scale of 4 paces a 1 ms robot period at 250 us of wall time.
TEST(PacedRobotTest, TimeScaleShortensTheWallPeriod) {
  control::MockRobot mock(0.001);
  PacedRobot paced(&mock, 4.0, 100);
  ASSERT_TRUE(paced.Init().ok());
  ASSERT_TRUE(paced.Enable().ok());
  EXPECT_EQ(paced.wall_period_ns(), 250000);
}

TEST(CycleTimingTest, Percentiles) {
  CycleTiming t;
  for (int i = 100; i >= 0; --i) t.start_error_s.push_back(i);
  EXPECT_EQ(t.Median(), 50.0);
  EXPECT_EQ(t.Percentile(99), 99.0);
  EXPECT_EQ(t.Max(), 100.0);
}

}  // namespace
}  // namespace ramone::robot

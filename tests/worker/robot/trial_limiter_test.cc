#include "worker/robot/trial_limiter.h"

#include <gtest/gtest.h>

#include <stdexcept>

namespace ramone::robot {
namespace {

TEST(TrialLimiterTest, CapsTrialsInAnyHour) {
  EXPECT_THROW(TrialLimiter(0), std::invalid_argument);
  TrialLimiter l(3);
  for (double t : {0.0, 10.0, 20.0}) {
    EXPECT_EQ(l.WaitBefore(t), 0.0);
    l.Start(t);
  }
  EXPECT_DOUBLE_EQ(l.WaitBefore(30.0), 3570.0);  // until the first is an hour old
  EXPECT_DOUBLE_EQ(l.WaitBefore(3599.0), 1.0);
  EXPECT_EQ(l.WaitBefore(3600.0), 0.0);
  l.Start(3600.0);
  EXPECT_DOUBLE_EQ(l.WaitBefore(3600.0), 10.0);  // the second one now
  EXPECT_EQ(l.in_window(3600.0), 3u);
}

}  // namespace
}  // namespace ramone::robot

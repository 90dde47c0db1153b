#include "control/episode_log.h"

#include <gtest/gtest.h>

namespace ramone::control {
namespace {

TEST(EpisodeLog, WindowStartsAtTheTouchdownThatBeganTheSixthLastStep) {
  EpisodeLog log;
  log.Start(0.5, 1.0, 0);
  // Touchdown i at t = 0.5 + i, body at x = 1 + 0.1 i, legs alternating from leg 1.
  for (int i = 1; i <= 9; ++i) log.Touchdown(0.5 + i, 1.0 + 0.1 * i, i % 2);
  EXPECT_EQ(log.steps(), 9);
  // Nine steps: the sixth-last began at touchdown 3.
  EXPECT_DOUBLE_EQ(log.window_start_time(), 3.5);
  EXPECT_DOUBLE_EQ(log.window_start_x(), 1.3);
  EXPECT_DOUBLE_EQ(log.last_touchdown_time(), 9.5);
  EXPECT_TRUE(log.alternating());
}

TEST(EpisodeLog, WithSixStepsOrFewerTheWindowIsTheWholeEpisode) {
  EpisodeLog log;
  log.Start(0.25, -0.5, 1);
  for (int i = 1; i <= kSpeedWindowSteps; ++i) log.Touchdown(i, 0.2 * i, (i + 1) % 2);
  EXPECT_DOUBLE_EQ(log.window_start_time(), 0.25);
  EXPECT_DOUBLE_EQ(log.window_start_x(), -0.5);
  log.Touchdown(7.0, 1.4, 0);
  EXPECT_DOUBLE_EQ(log.window_start_time(), 1.0);  // touchdown 1
  EXPECT_DOUBLE_EQ(log.window_start_x(), 0.2);
}

TEST(EpisodeLog, TheSameLegTwiceBreaksTheAlternation) {
  EpisodeLog log;
  log.Start(0.0, 0.0, 0);
  log.Touchdown(1.0, 0.3, 1);
  EXPECT_TRUE(log.alternating());
  log.Touchdown(2.0, 0.6, 1);
  EXPECT_FALSE(log.alternating());
  log.Touchdown(3.0, 0.9, 0);
  EXPECT_FALSE(log.alternating());  // once broken, it stays broken
}

TEST(EpisodeLog, TheFirstFallWinsAndStartResetsEverything) {
  EpisodeLog log;
  log.Start(0.0, 0.0, 0);
  log.Touchdown(1.0, 0.3, 1);
  log.Fall(2.5, FallReason::kPitch);
  log.Fall(3.0, FallReason::kLowBody);
  log.End(2.5, 0.7, 12.0);
  EXPECT_TRUE(log.fell());
  EXPECT_EQ(log.reason(), FallReason::kPitch);
  EXPECT_DOUBLE_EQ(log.fall_time(), 2.5);
  EXPECT_DOUBLE_EQ(log.end_x(), 0.7);
  EXPECT_DOUBLE_EQ(log.energy_j(), 12.0);

  log.Start(4.0, 2.0, 1);
  EXPECT_FALSE(log.fell());
  EXPECT_EQ(log.steps(), 0);
  EXPECT_TRUE(log.alternating());
  EXPECT_DOUBLE_EQ(log.energy_j(), 0.0);
  EXPECT_DOUBLE_EQ(log.end_time(), 4.0);
  EXPECT_DOUBLE_EQ(log.window_start_x(), 2.0);
}

}  // namespace
}  // namespace ramone::control

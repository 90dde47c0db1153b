#include "control/score.h"

#include <gtest/gtest.h>

#include <cmath>

namespace ramone::control {
namespace {

constexpr double kMass = 10.5;
constexpr double kG = 9.81;

// A robot stepping every `period` s at `speed` m/s from t = 0, legs alternating.
EpisodeLog Walk(int steps, double period, double speed, double end, double energy) {
  EpisodeLog log;
  log.Start(0.0, 0.0, 0);
  for (int i = 1; i <= steps; ++i) log.Touchdown(i * period, speed * i * period, i % 2);
  log.End(end, speed * end, energy);
  return log;
}

TEST(Score, WalkingCostIsThePapersFormula) {
  const EpisodeParams p;
  const EpisodeLog log = Walk(14, 0.5, 0.38, 7.0, 80.0);
  const pb::EpisodeResult r = Score(log, p, 0.4, kMass, kG);
  EXPECT_FALSE(r.fell());
  EXPECT_EQ(r.steps(), 14);
  EXPECT_NEAR(r.mean_speed(), 0.38, 1e-12);
  EXPECT_NEAR(r.speed_error(), -0.02, 1e-12);
  EXPECT_NEAR(r.cot(), 80.0 / (kMass * kG * 0.38 * 7.0), 1e-12);
  EXPECT_DOUBLE_EQ(r.cost(), 30.0 * r.cot() + 1000.0 * r.speed_error() * r.speed_error());
  EXPECT_TRUE(r.walking());
  EXPECT_DOUBLE_EQ(r.fall_time(), 7.0);
  EXPECT_DOUBLE_EQ(r.sim_time(), 7.0);
}

TEST(Score, FallCostsHundredPlusTwentyPerSecondLeft) {
  const EpisodeParams p;
  EpisodeLog log;
  log.Start(0.0, 0.0, 0);
  log.Touchdown(0.5, 0.2, 1);
  log.Fall(2.25, FallReason::kLowBody);
  log.End(2.25, 0.7, 30.0);
  const pb::EpisodeResult r = Score(log, p, 0.4, kMass, kG);
  EXPECT_TRUE(r.fell());
  EXPECT_FALSE(r.walking());
  EXPECT_DOUBLE_EQ(r.fall_time(), 2.25);
  EXPECT_DOUBLE_EQ(r.cost(), 100.0 + 20.0 * (7.0 - 2.25));
  EXPECT_EQ(r.fall_reason(), "main body too low");
}

TEST(Score, MeanSpeedIsOverTheLastSixStepsToTheEnd) {
  const EpisodeParams p;
  // Ten steps of 0.5 s at 0.5 m/s, then the robot stands still until 7 s.
  EpisodeLog log;
  log.Start(0.0, 0.0, 0);
  for (int i = 1; i <= 10; ++i) log.Touchdown(0.5 * i, 0.25 * i, i % 2);
  log.End(7.0, 2.5, 50.0);
  // Window from touchdown 4 (t = 2, x = 1) to the end: 1.5 m in 5 s.
  EXPECT_DOUBLE_EQ(log.window_start_time(), 2.0);
  const pb::EpisodeResult r = Score(log, p, 0.5, kMass, kG);
  EXPECT_NEAR(r.mean_speed(), 1.5 / 5.0, 1e-12);
  EXPECT_FALSE(r.walking());  // 0.3 m/s is 40 % slow
}

TEST(Score, FewerThanSixStepsUseTheWholeEpisode) {
  const EpisodeParams p;
  const EpisodeLog log = Walk(5, 1.2, 0.3, 7.0, 40.0);
  EXPECT_DOUBLE_EQ(log.window_start_time(), 0.0);
  const pb::EpisodeResult r = Score(log, p, 0.3, kMass, kG);
  EXPECT_NEAR(r.mean_speed(), 0.3, 1e-12);
  EXPECT_FALSE(r.walking());  // only five steps
}

TEST(Score, StandingStillHasNoSmallCot) {
  const EpisodeParams p;
  EpisodeLog log;
  log.Start(0.0, 0.0, 0);
  log.End(7.0, 0.001, 20.0);  // a millimetre in 7 s
  const pb::EpisodeResult r = Score(log, p, 0.1, kMass, kG);
  EXPECT_NEAR(r.cot(), 20.0 / (kMass * kG * p.min_distance_m), 1e-12);
  EXPECT_FALSE(r.walking());
}

TEST(Score, StallScoresAsAFallAtItsMoment) {
  const EpisodeParams p;
  // Three quick steps, then no touchdown for 3 s: the episode ends at 1.5 + 3 s.
  EpisodeLog log;
  log.Start(0.0, 0.0, 0);
  for (int i = 1; i <= 3; ++i) log.Touchdown(0.5 * i, 0.5 * i, i % 2);
  log.Fall(4.5, FallReason::kStall);
  log.End(4.5, 1.6, 30.0);
  const pb::EpisodeResult stalled = Score(log, p, 1.0, kMass, kG);
  EXPECT_TRUE(stalled.fell());
  EXPECT_DOUBLE_EQ(stalled.cost(), 100.0 + 20.0 * 2.5);
  EXPECT_FALSE(stalled.walking());
  const pb::EpisodeResult walking = Score(Walk(20, 0.35, 0.95, 7.0, 150.0), p, 1.0, kMass, kG);
  EXPECT_TRUE(walking.walking());
  EXPECT_LT(walking.cost(), stalled.cost());
}

TEST(Score, NonAlternatingStepsAreNotWalking) {
  const EpisodeParams p;
  EpisodeLog log;
  log.Start(0.0, 0.0, 0);
  for (int i = 1; i <= 10; ++i) log.Touchdown(0.5 * i, 0.2 * i, i < 5 ? i % 2 : 0);
  log.End(7.0, 2.8, 60.0);
  EXPECT_FALSE(log.alternating());
  EXPECT_FALSE(Score(log, p, 0.4, kMass, kG).walking());
}

TEST(Score, SpeedToleranceIsTwentyFivePercent) {
  const EpisodeParams p;
  EXPECT_TRUE(Score(Walk(12, 0.5, 0.31, 7.0, 50.0), p, 0.4, kMass, kG).walking());
  EXPECT_FALSE(Score(Walk(12, 0.5, 0.29, 7.0, 50.0), p, 0.4, kMass, kG).walking());
  EXPECT_FALSE(Score(Walk(12, 0.5, 0.51, 7.0, 50.0), p, 0.4, kMass, kG).walking());
}

}  // namespace
}  // namespace ramone::control

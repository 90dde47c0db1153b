#include "control/design_objective.h"

#include <gtest/gtest.h>

#include <stdexcept>

#include "control/episode.h"
#include "control/gait_design.h"
#include "control/gait_library.h"
#include "sim/model_params.h"

namespace ramone::control {
namespace {

pb::GaitDesignConfig Config() {
  pb::GaitDesignConfig c;
  for (double v : {0.1, 0.1, 120.0, 120.0}) c.add_gains(v);
  c.set_not_walking_penalty(50);
  c.set_min_clearance_m(0.025);
  c.set_clearance_penalty(1000);
  return c;
}

TEST(DesignObjective, ScoringRefusesMissingOrBadFields) {
  EXPECT_NO_THROW(ScoringFromProto(Config()));
  pb::GaitDesignConfig c = Config();
  c.clear_gains();
  EXPECT_THROW(ScoringFromProto(c), std::invalid_argument);
  c = Config();
  c.set_gains(1, -1.0);
  EXPECT_THROW(ScoringFromProto(c), std::invalid_argument);
  c = Config();
  c.clear_min_clearance_m();
  EXPECT_THROW(ScoringFromProto(c), std::invalid_argument);
  c = Config();
  c.set_clearance_penalty(-1);
  EXPECT_THROW(ScoringFromProto(c), std::invalid_argument);
}

// The library's 0.4 m/s gait with the hand-tuned gains walks; its score is its cost plus the
// clearance term, which grows by the penalty per metre of a raised clearance demand.
TEST(DesignObjective, ScoreIsTheCostPlusThePenalties) {
  const sim::ModelParams model;
  sim::Simulation sim(model);
  const Gait& gait = DefaultGaitLibrary().ForSpeed(0.4);
  const EpisodeParams params;
  DesignScoring scoring = ScoringFromProto(Config());
  const DesignScore s = ScoreGait(&sim, gait, 0.4, params, Disturbance{}, scoring, true);
  ASSERT_TRUE(s.episode.walking()) << s.episode.fall_reason();
  EXPECT_GT(s.clearance, 0.0);
  EXPECT_LT(s.clearance, 0.3);
  EXPECT_DOUBLE_EQ(s.score, s.episode.cost() + 1000.0 * std::max(0.0, 0.025 - s.clearance));
  ASSERT_TRUE(s.periodic.has_value());
  EXPECT_GE(s.periodic_leg, 0);

  scoring.min_clearance = 0.3;  // out of reach: the penalty applies in full
  const DesignScore high = ScoreGait(&sim, gait, 0.4, params, Disturbance{}, scoring);
  EXPECT_EQ(high.episode.cost(), s.episode.cost());
  EXPECT_NEAR(high.score - high.episode.cost(), 1000.0 * (0.3 - s.clearance), 1e-9);
  EXPECT_FALSE(high.periodic.has_value());
}

// An episode that does not walk (no gains: the legs go limp) costs the not-walking penalty.
TEST(DesignObjective, NotWalkingIsPenalised) {
  const sim::ModelParams model;
  sim::Simulation sim(model);
  const Gait& gait = DefaultGaitLibrary().ForSpeed(0.4);
  pb::GaitDesignConfig c = Config();
  for (int i = 0; i < 4; ++i) c.set_gains(i, 0.0);
  const DesignScore s =
      ScoreGait(&sim, gait, 0.4, EpisodeParams{}, Disturbance{}, ScoringFromProto(c));
  ASSERT_FALSE(s.episode.walking());
  EXPECT_GE(s.score, s.episode.cost() + 50.0);
}

}  // namespace
}  // namespace ramone::control

namespace ramone::control {
namespace {

// From standing: the second episode is the library's standing start with the candidate in
// place of the library's gait, and its cost (+ the penalty when it does not walk) is added.
TEST(DesignObjective, FromStandingAddsTheLibrarysStandingEpisode) {
  const sim::ModelParams model;
  sim::Simulation sim(model);
  const GaitLibrary& lib = DefaultGaitLibrary();
  const Gait& gait = lib.ForSpeed(0.4);
  DesignScoring scoring = ScoringFromProto(Config());
  const DesignScore orbit = ScoreGait(&sim, gait, 0.4, EpisodeParams{}, Disturbance{}, scoring);
  scoring.from_standing = true;
  const DesignScore both =
      ScoreGait(&sim, gait, 0.4, EpisodeParams{}, Disturbance{}, scoring, false, &lib);
  ASSERT_TRUE(both.standing.has_value());
  EXPECT_EQ(both.episode.cost(), orbit.episode.cost());
  EXPECT_DOUBLE_EQ(both.score,
                   orbit.score + both.standing->cost() + (both.standing->walking() ? 0.0 : 50.0));
  // The library's gait at 0.4 m/s replaced by itself is the library: the same standing episode.
  EpisodeParams standing;
  standing.start = pb::START_STANDING;
  standing.control_period_s = 0.001;
  const pb::EpisodeResult direct = RunEpisode(&sim, lib, scoring.gains, 0.4, standing);
  EXPECT_EQ(both.standing->cost(), direct.cost());
  EXPECT_EQ(WithGait(lib, gait).content_hash(), lib.content_hash());
}

}  // namespace
}  // namespace ramone::control

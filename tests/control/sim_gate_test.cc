#include "control/sim_gate.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "control/scenario.h"

namespace ramone::control {
namespace {

pb::EpisodeResult Episode(bool walking) {
  pb::EpisodeResult e;
  e.set_walking(walking);
  e.set_fell(!walking);
  e.set_fall_reason(walking ? "" : "pitch");
  return e;
}

pb::ScenarioSummary Walking(int walking, int of) {
  pb::ScenarioSummary s;
  s.set_scenarios(of);
  s.set_walking(walking);
  return s;
}

pb::SimGate Settings(int scenarios, double min_walking) {
  pb::SimGate g;
  g.set_speed(0.4);
  for (double v : {0.1, 0.1, 120.0, 120.0}) g.add_gains(v);
  g.set_start(pb::START_STANDING);
  g.mutable_episode()->set_duration_s(7.0);
  g.set_scenarios(scenarios);
  g.set_min_walking(min_walking);
  if (scenarios > 0) {
    *g.mutable_robustness() = ResolveRobustness({});
    g.set_seed(5);
  }
  return g;
}

TEST(SimGateTest, ScenariosAreTheValidationSetOfTheGatesSeedAndSpeed) {
  const pb::SimGate s = Settings(4, 1.0);
  const std::vector<pb::Scenario> drawn = SimGateScenarios(s);
  const std::vector<pb::Scenario> expected =
      DrawScenarios(s.robustness(), 5, 0.4, 0, 4, ScenarioStream::kValidation);
  ASSERT_EQ(drawn.size(), 4u);
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(drawn[i].SerializeAsString(), expected[i].SerializeAsString());
  }
  EXPECT_TRUE(SimGateScenarios(Settings(0, 1.0)).empty());
}

TEST(SimGateTest, TheNominalMustWalkAndEnoughScenarios) {
  const pb::SimGate s = Settings(4, 0.75);
  EXPECT_TRUE(DecideSimGate(s, Episode(true), Walking(3, 4)).passed());
  EXPECT_FALSE(DecideSimGate(s, Episode(true), Walking(2, 4)).passed());
  EXPECT_FALSE(DecideSimGate(s, Episode(false), Walking(4, 4)).passed());
  // Without scenarios the nominal alone decides.
  EXPECT_TRUE(DecideSimGate(Settings(0, 1.0), Episode(true), {}).passed());
  EXPECT_FALSE(DecideSimGate(Settings(0, 1.0), Episode(false), {}).passed());
  // The verdict is the settings with passed and evidence set.
  const pb::SimGate g = DecideSimGate(s, Episode(false), Walking(4, 4));
  EXPECT_EQ(g.episode().SerializeAsString(), s.episode().SerializeAsString());
  EXPECT_EQ(g.seed(), 5u);
  EXPECT_NE(g.evidence().find("does not walk"), std::string::npos) << g.evidence();
  EXPECT_NE(g.evidence().find("fell: pitch"), std::string::npos) << g.evidence();
  EXPECT_NE(g.evidence().find("4/4"), std::string::npos) << g.evidence();
}

TEST(SimGateTest, TheRobotStagesFormRecordsSpeedGainsAndShareWithoutTheEpisode) {
  pb::RobotValidationConfig rv;
  rv.set_duration_s(7.0);
  rv.set_gate_min_walking(0.5);
  const pb::SimGate g = DecideSimGate(rv, 0.4, {0.1, 0.2, 100, 110}, Episode(true), Walking(1, 2));
  EXPECT_TRUE(g.passed());
  EXPECT_FALSE(g.has_episode());
  EXPECT_EQ(g.start(), pb::START_STANDING);
  EXPECT_DOUBLE_EQ(g.speed(), 0.4);
  ASSERT_EQ(g.gains_size(), 4);
  EXPECT_DOUBLE_EQ(g.gains(3), 110);
  EXPECT_NE(g.evidence().find("7 s"), std::string::npos) << g.evidence();
  EXPECT_NE(g.evidence().find("1/2"), std::string::npos) << g.evidence();
}

}  // namespace
}  // namespace ramone::control

#include "control/scenario.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <stdexcept>
#include <string>

namespace ramone::control {
namespace {

TEST(ScenarioTest, DefaultsAreFilledAndInRange) {
  const pb::RobustnessConfig r = ResolveRobustness({});
  EXPECT_EQ(r.scenarios(), 8);
  EXPECT_EQ(r.validation_scenarios(), 64);
  EXPECT_EQ(r.validation_duration_s(), 30.0);
  EXPECT_EQ(r.time_steps_size(), 2);
  EXPECT_DOUBLE_EQ(r.friction().min(), 0.6);
  EXPECT_TRUE(r.sensitivity());
  // Resolving twice changes nothing (config.textproto round trip).
  EXPECT_EQ(ResolveRobustness(r).SerializeAsString(), r.SerializeAsString());
}

void ExpectError(const pb::RobustnessConfig& c, const std::string& field) {
  try {
    ResolveRobustness(c);
    FAIL() << "expected an error naming " << field;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
  }
}

TEST(ScenarioTest, BadSettingsNameTheField) {
  pb::RobustnessConfig c;
  c.set_scenarios(0);
  ExpectError(c, "robustness.scenarios");
  c.Clear();
  c.mutable_friction()->set_min(0.9);
  c.mutable_friction()->set_max(0.5);
  ExpectError(c, "robustness.friction");
  c.Clear();
  c.mutable_main_body_mass_scale()->set_min(0);
  c.mutable_main_body_mass_scale()->set_max(1);
  ExpectError(c, "robustness.main_body_mass_scale.min");
  c.Clear();
  c.add_time_steps(0.1);
  ExpectError(c, "robustness.time_steps[0]");
  c.Clear();
  c.set_push_probability(1.5);
  ExpectError(c, "robustness.push_probability");
  c.Clear();
  c.set_validation_duration_s(std::nan(""));
  ExpectError(c, "robustness.validation_duration_s");
  c.Clear();
  c.set_validation_scenarios(0);
  ExpectError(c, "robustness.validation_scenarios");
  c.Clear();
  c.mutable_encoder_noise()->set_max(std::numeric_limits<double>::infinity());
  ExpectError(c, "robustness.encoder_noise");
}

TEST(ScenarioTest, DrawsArePureAndDifferByEveryKey) {
  const pb::RobustnessConfig r = ResolveRobustness({});
  const auto key = [&](std::uint64_t seed, double speed, std::int64_t gen, int i,
                       ScenarioStream st) {
    return DrawScenario(r, seed, speed, gen, i, st).SerializeAsString();
  };
  const std::string a = key(1, 0.4, 3, 2, ScenarioStream::kTraining);
  EXPECT_EQ(a, key(1, 0.4, 3, 2, ScenarioStream::kTraining));
  std::set<std::string> all = {a};
  for (const std::string& b :
       {key(2, 0.4, 3, 2, ScenarioStream::kTraining), key(1, 0.5, 3, 2, ScenarioStream::kTraining),
        key(1, 0.4, 4, 2, ScenarioStream::kTraining), key(1, 0.4, 3, 1, ScenarioStream::kTraining),
        key(1, 0.4, 3, 2, ScenarioStream::kValidation)}) {
    EXPECT_TRUE(all.insert(b).second) << "two keys drew the same scenario";
  }
}

TEST(ScenarioTest, DrawsFollowTheirDistributions) {
  const pb::RobustnessConfig r = ResolveRobustness({});
  const auto set = DrawScenarios(r, 1, 0.7, 0, 2000, ScenarioStream::kValidation);
  int pushes = 0, delays = 0, short_steps = 0;
  double mass_min = 9, mass_max = 0, k_min = 9, k_max = 0;
  for (const auto& s : set) {
    EXPECT_GE(s.friction(), 0.6);
    EXPECT_LE(s.friction(), 1.0);
    EXPECT_GE(s.initial_speed_scale(), 0.85);
    EXPECT_LE(s.initial_speed_scale(), 1.15);
    EXPECT_LE(std::abs(s.initial_pitch_offset()), 0.05);
    EXPECT_TRUE(s.time_step() == 0.00025 || s.time_step() == 0.0005);
    short_steps += s.time_step() == 0.00025;
    mass_min = std::min(mass_min, s.main_body_mass_scale());
    mass_max = std::max(mass_max, s.main_body_mass_scale());
    k_min = std::min(k_min, s.ground_stiffness_scale());
    k_max = std::max(k_max, s.ground_stiffness_scale());
    if (s.has_push_force()) {
      ++pushes;
      EXPECT_GE(std::abs(s.push_force()), 3.0);
      EXPECT_LE(std::abs(s.push_force()), 10.0);
      EXPECT_GE(s.push_time(), 1.0);
      EXPECT_LE(s.push_time(), 5.0);
    }
    delays += s.sensor_delay_steps();
    EXPECT_GE(s.encoder_noise(), 0.0002);
    EXPECT_LE(s.encoder_noise(), 0.001);
  }
  EXPECT_NEAR(pushes / 2000.0, 0.5, 0.05);
  EXPECT_NEAR(delays / 2000.0, 0.5, 0.05);
  EXPECT_NEAR(short_steps / 2000.0, 0.5, 0.05);
  EXPECT_LT(mass_min, 0.955);
  EXPECT_GT(mass_max, 1.045);
  EXPECT_LT(k_min, 1 / 2.8);  // log-uniform over [1/3, 3]
  EXPECT_GT(k_max, 2.8);
}

pb::Result Episode(double cost, bool walking, double cot, double err, int scuffs) {
  pb::Result r;
  r.set_cost(cost);
  r.mutable_episode()->set_cost(cost);
  r.mutable_episode()->set_walking(walking);
  r.mutable_episode()->set_fell(!walking);
  r.mutable_episode()->set_cot(cot);
  r.mutable_episode()->set_speed_error(err);
  r.mutable_episode()->set_scuffs(scuffs);
  r.mutable_episode()->set_steps(10);
  return r;
}

TEST(ScenarioTest, SummaryCountsAndPercentiles) {
  std::vector<pb::Result> rs;
  for (int i = 0; i < 10; ++i) rs.push_back(Episode(10 + i, true, 0.1 * (i + 1), -0.01 * i, 1));
  rs.push_back(Episode(200, false, 5, 1, 2));
  const pb::ScenarioSummary s = Summarize(rs);
  EXPECT_EQ(s.scenarios(), 11);
  EXPECT_EQ(s.walking(), 10);
  EXPECT_EQ(s.falls(), 1);
  EXPECT_EQ(s.scuffs(), 12);
  EXPECT_EQ(s.steps(), 110);
  EXPECT_NEAR(s.cost_mean(), (145.0 + 200.0) / 11, 1e-12);
  EXPECT_NEAR(s.cot_mean(), 0.55, 1e-12);  // walking only
  EXPECT_NEAR(s.cot_p90(), 0.91, 1e-12);   // 0.9 + 0.1 * (1.0 - 0.9)
  EXPECT_NEAR(s.abs_speed_error_mean(), 0.045, 1e-12);
  rs.back().set_error("boom");
  EXPECT_TRUE(std::isinf(Summarize(rs).cost_mean()));
  EXPECT_EQ(Summarize(rs).errors(), 1);
  EXPECT_TRUE(std::isnan(Summarize({Episode(150, false, 1, 1, 0)}).cot_mean()));
}

TEST(ScenarioTest, BetterSummaryPrefersWalkingThenCost) {
  pb::ScenarioSummary a, b;
  a.set_scenarios(8);
  b.set_scenarios(8);
  a.set_walking(7);
  a.set_cost_mean(20);
  b.set_walking(6);
  b.set_cost_mean(10);
  EXPECT_TRUE(BetterSummary(a, b));
  EXPECT_FALSE(BetterSummary(b, a));
  b.set_walking(7);
  EXPECT_TRUE(BetterSummary(b, a));
  b.set_scenarios(16);  // 7/16 < 7/8
  EXPECT_TRUE(BetterSummary(a, b));
}

}  // namespace
}  // namespace ramone::control

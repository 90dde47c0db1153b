#include "coordinator/robot_validation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "control/scenario.h"
#include "control/sim_gate.h"

namespace ramone::coordinator {
namespace {

pb::JobConfig EpisodeJob() {
  pb::JobConfig job;
  job.set_job_id("j");
  job.set_objective(pb::OBJECTIVE_EPISODE);
  job.mutable_episode()->set_duration_s(5.0);
  job.mutable_model()->set_time_step(0.0005);
  return job;
}

pb::EpisodeResult Episode(bool walking, double cot, double speed_error) {
  pb::EpisodeResult e;
  e.set_walking(walking);
  e.set_fell(!walking);
  e.set_cot(cot);
  e.set_speed_error(speed_error);
  return e;
}

TEST(RobotValidationTest, ResolvesDefaultsAndRefusesWhatCannotRunOnARobot) {
  pb::JobConfig job = EpisodeJob();
  const pb::RobotValidationConfig r = ResolveRobotValidation({}, job);
  EXPECT_EQ(r.trials(), 3);
  EXPECT_DOUBLE_EQ(r.duration_s(), 5.0);  // the job's episode
  EXPECT_DOUBLE_EQ(r.task_timeout_s(), 900.0);
  EXPECT_EQ(r.gate_scenarios(), 0);  // no robustness section
  EXPECT_DOUBLE_EQ(r.gate_min_walking(), 1.0);

  job.mutable_robustness()->set_validation_scenarios(16);
  EXPECT_EQ(ResolveRobotValidation({}, job).gate_scenarios(), 16);

  pb::RobotValidationConfig scen;
  scen.set_gate_scenarios(4);
  EXPECT_THROW(ResolveRobotValidation(scen, EpisodeJob()), std::invalid_argument);
  pb::JobConfig analytic;
  analytic.set_objective(pb::OBJECTIVE_SPHERE);
  EXPECT_THROW(ResolveRobotValidation({}, analytic), std::invalid_argument);
}

TEST(RobotValidationTest, TasksRunTheRobotsEpisodeAndOnlyTrialsCarryTheGate) {
  pb::JobConfig job = EpisodeJob();
  *job.mutable_robot_validation() = ResolveRobotValidation({}, job);
  const pb::EpisodeConfig e = RobotEpisodeConfig(job);
  EXPECT_EQ(e.start(), pb::START_STANDING);
  EXPECT_DOUBLE_EQ(e.control_period_s(), 0.001);
  EXPECT_DOUBLE_EQ(e.duration_s(), 5.0);

  const std::vector<double> gains{0.1, 0.2, 100, 110};
  const pb::Task sim = RobotStageTask(job, 7, 0.4, gains, nullptr, nullptr);
  EXPECT_EQ(sim.task_id(), 7u);
  EXPECT_FALSE(sim.has_sim_gate());
  EXPECT_TRUE(sim.has_model());
  EXPECT_EQ(sim.episode().start(), pb::START_STANDING);

  const pb::SimGate gate =
      control::DecideSimGate(job.robot_validation(), 0.4, gains, Episode(true, 0.2, 0.01), {});
  const pb::Task robot = RobotStageTask(job, 8, 0.4, gains, nullptr, &gate);
  ASSERT_TRUE(robot.has_sim_gate());
  EXPECT_TRUE(robot.sim_gate().passed());
  EXPECT_EQ(robot.sim_gate().start(), pb::START_STANDING);
  EXPECT_EQ(robot.sim_gate().speed(), robot.speed());
  ASSERT_EQ(robot.sim_gate().gains_size(), robot.x_size());
  for (int i = 0; i < robot.x_size(); ++i) EXPECT_EQ(robot.sim_gate().gains(i), robot.x(i));
}

TEST(RobotValidationTest, TheGatePassesOnlyWhenTheNominalAndEnoughScenariosWalk) {
  pb::JobConfig job = EpisodeJob();
  job.mutable_robustness()->set_validation_scenarios(10);
  pb::RobotValidationConfig rv = ResolveRobotValidation({}, job);
  const std::vector<double> gains{0.1, 0.1, 120, 120};
  pb::ScenarioSummary all;
  all.set_scenarios(10);
  all.set_walking(10);
  pb::ScenarioSummary nine = all;
  nine.set_walking(9);
  EXPECT_TRUE(control::DecideSimGate(rv, 0.4, gains, Episode(true, 0.2, 0), all).passed());
  EXPECT_FALSE(control::DecideSimGate(rv, 0.4, gains, Episode(true, 0.2, 0), nine).passed());
  EXPECT_FALSE(control::DecideSimGate(rv, 0.4, gains, Episode(false, 0.2, 0), all).passed());
  rv.set_gate_min_walking(0.9);
  const pb::SimGate g = control::DecideSimGate(rv, 0.4, gains, Episode(true, 0.2, 0), nine);
  EXPECT_TRUE(g.passed());
  EXPECT_NE(g.evidence().find("9/10"), std::string::npos) << g.evidence();
  EXPECT_EQ(g.start(), pb::START_STANDING);
  EXPECT_EQ(g.gains_size(), 4);
}

// The gate record names what the gate ran, so that a robot worker can run it again: the
// robot's episode, the job's library and model, and the held-out scenarios it draws.
TEST(RobotValidationTest, TheGateRecordsItsSettingsAndTheirScenarios) {
  pb::JobConfig job = EpisodeJob();
  job.set_seed(9);
  job.set_gait_library("abc");
  *job.mutable_robustness() = control::ResolveRobustness({});
  *job.mutable_robot_validation() = ResolveRobotValidation({}, job);
  job.mutable_robot_validation()->set_gate_scenarios(3);
  job.mutable_robot_validation()->set_gate_min_walking(0.5);
  const std::vector<double> gains{0.1, 0.1, 120, 120};
  const pb::SimGate s = SimGateSettings(job, 0.4, gains);
  EXPECT_FALSE(s.passed());
  EXPECT_EQ(s.start(), pb::START_STANDING);
  EXPECT_EQ(s.episode().SerializeAsString(), RobotEpisodeConfig(job).SerializeAsString());
  EXPECT_EQ(s.gait_library(), "abc");
  EXPECT_DOUBLE_EQ(s.model().time_step(), 0.0005);
  EXPECT_EQ(s.scenarios(), 3);
  EXPECT_DOUBLE_EQ(s.min_walking(), 0.5);
  EXPECT_EQ(s.seed(), 9u);
  const std::vector<pb::Scenario> drawn = control::SimGateScenarios(s);
  const std::vector<pb::Scenario> expected =
      control::DrawScenarios(job.robustness(), 9, 0.4, 0, 3, control::ScenarioStream::kValidation);
  ASSERT_EQ(drawn.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(drawn[i].SerializeAsString(), expected[i].SerializeAsString());
  }
  pb::ScenarioSummary two;
  two.set_scenarios(3);
  two.set_walking(2);
  const pb::SimGate g = control::DecideSimGate(s, Episode(true, 0.2, 0), two);
  EXPECT_TRUE(g.passed());
  EXPECT_EQ(g.episode().SerializeAsString(), s.episode().SerializeAsString());
  EXPECT_NE(g.evidence().find("2/3"), std::string::npos) << g.evidence();
  two.set_walking(1);
  EXPECT_FALSE(control::DecideSimGate(s, Episode(true, 0.2, 0), two).passed());
  // Without scenarios none is drawn.
  job.mutable_robot_validation()->set_gate_scenarios(0);
  EXPECT_TRUE(control::SimGateScenarios(SimGateSettings(job, 0.4, gains)).empty());
}

TEST(RobotValidationTest, TrialMeansAreOverTheWalkingTrials) {
  std::vector<pb::Result> trials(3);
  *trials[0].mutable_episode() = Episode(true, 0.20, 0.02);
  *trials[1].mutable_episode() = Episode(true, 0.30, -0.04);
  *trials[2].mutable_episode() = Episode(false, 5.0, -0.3);  // fell: not in the means
  pb::RobotStageResult r;
  SummarizeTrials(trials, &r);
  EXPECT_EQ(r.trials_size(), 3);
  EXPECT_EQ(r.trials_walking(), 2);
  EXPECT_NEAR(r.robot_cot_mean(), 0.25, 1e-12);
  EXPECT_NEAR(r.robot_speed_error_mean(), -0.01, 1e-12);
  trials.resize(1);
  trials[0].mutable_episode()->set_walking(false);
  SummarizeTrials(trials, &r);
  EXPECT_EQ(r.trials_size(), 1);
  EXPECT_TRUE(std::isnan(r.robot_cot_mean()));
}

}  // namespace
}  // namespace ramone::coordinator

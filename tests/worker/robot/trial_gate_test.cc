#include "worker/robot/trial_gate.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "control/episode_params.h"
#include "control/gains.h"
#include "control/gait_library.h"
#include "control/scenario.h"
#include "control/sim_gate.h"
#include "coordinator/job_config.h"
#include "coordinator/robot_validation.h"
#include "worker/sim_backend.h"

namespace ramone::robot {
namespace {

// A job with the robot stage as the coordinator resolves it: the hand-tuned gains at 0.4 m/s,
// 7 s standing-start gate episodes and two held-out scenarios.
pb::JobConfig Job() {
  coordinator::JobDefaults d;
  const auto hand = control::GainValues(control::HandTunedGains());
  d.episode_initial.assign(hand.begin(), hand.end());
  d.episode = control::ToProto(control::EpisodeParams{});
  d.model = sim::ToProto(sim::ModelParams{});
  d.gait_library = control::DefaultGaitLibrary().content_hash();
  return coordinator::ResolveJobConfig(
      coordinator::ParseJobConfig(
          R"pb(
            job_id: "gate"
            seed: 3
            objective: OBJECTIVE_EPISODE
            speeds: [ 0.4 ]
            episode { duration_s: 7 }
            robustness { scenarios: 2 validation_scenarios: 2 sensitivity: false }
            robot_validation { trials: 1 duration_s: 7 gate_scenarios: 2 gate_min_walking: 1.0 }
          )pb",
          "test job"),
      d);
}

class TrialGateTest : public ::testing::Test {
 protected:
  std::shared_ptr<const control::GaitLibrary> gaits =
      std::make_shared<const control::GaitLibrary>(control::DefaultGaitLibrary());
  pb::JobConfig job = Job();
  std::vector<double> hand = [] {
    const auto g = control::GainValues(control::HandTunedGains());
    return std::vector<double>(g.begin(), g.end());
  }();

  // A robot trial as the coordinator sends it, carrying a passed gate for its own settings.
  pb::Task Trial(const std::vector<double>& gains) const {
    pb::SimGate gate = coordinator::SimGateSettings(job, 0.4, gains);
    gate.set_passed(true);
    return coordinator::RobotStageTask(job, 11, 0.4, gains, nullptr, &gate);
  }
};

// The worker's verdict is the coordinator's: the same episodes (nominal and the drawn
// scenarios) on a sim backend, judged by the same function; a task sent again is not
// simulated again.
TEST_F(TrialGateTest, RunsTheCoordinatorsGateAndRemembersItsVerdict) {
  TrialGate gate(sim::ModelParams{}, gaits, TrialLimits{});
  const pb::Task task = Trial(hand);
  const GateVerdict v = gate.Check(task);
  EXPECT_TRUE(v.passed) << v.refusal;
  EXPECT_FALSE(v.cached);
  EXPECT_EQ(gate.gates_simulated(), 1);
  EXPECT_EQ(gate.episodes(), 3);
  EXPECT_EQ(v.scenarios.scenarios(), 2);
  EXPECT_DOUBLE_EQ(v.walking_share(), 1.0);

  // What the coordinator's sweep computes for the same gains.
  const pb::SimGate settings = coordinator::SimGateSettings(job, 0.4, hand);
  worker::SimBackend sim(gaits);
  const pb::Result nominal =
      sim.Evaluate(coordinator::RobotStageTask(job, 1, 0.4, hand, nullptr, nullptr));
  std::vector<pb::Result> scen;
  for (const pb::Scenario& sc : control::SimGateScenarios(settings)) {
    scen.push_back(sim.Evaluate(coordinator::RobotStageTask(job, 2, 0.4, hand, &sc, nullptr)));
  }
  const pb::SimGate expected =
      control::DecideSimGate(settings, nominal.episode(), control::Summarize(scen));
  EXPECT_EQ(v.gate.passed(), expected.passed());
  EXPECT_EQ(v.gate.evidence(), expected.evidence());
  EXPECT_EQ(v.nominal.cot(), nominal.episode().cot());

  const GateVerdict again = gate.Check(task);
  EXPECT_TRUE(again.passed);
  EXPECT_TRUE(again.cached);
  EXPECT_EQ(gate.gates_simulated(), 1);
  EXPECT_EQ(gate.episodes(), 3);
  EXPECT_EQ(again.gate.evidence(), v.gate.evidence());
}

// Gains that were never simulated, with a gate record that claims they passed: the worker's
// own nominal episode falls, the trial is refused, and the scenarios are not run.
TEST_F(TrialGateTest, UngatedGainsAreRefusedOnTheWorkersOwnSimulation) {
  TrialGate gate(sim::ModelParams{}, gaits, TrialLimits{});
  const GateVerdict v = gate.Check(Trial({0.1, 0.1, 2.0, 2.0}));
  EXPECT_FALSE(v.passed);
  EXPECT_NE(v.refusal.find("do not pass the sim-gate on this worker"), std::string::npos)
      << v.refusal;
  EXPECT_FALSE(v.nominal.walking());
  EXPECT_EQ(gate.episodes(), 1);
}

// A gate record for other settings than the trial's, or short of the worker's own
// requirements, is refused without simulating anything.
TEST_F(TrialGateTest, AGateForOtherSettingsIsRefusedWithoutSimulating) {
  TrialLimits limits;
  limits.min_gate_scenarios = 2;
  limits.min_gate_walking = 0.9;
  TrialGate gate(sim::ModelParams{}, gaits, limits);
  const pb::Task good = Trial(hand);
  struct Case {
    const char* name;
    void (*forge)(pb::Task*);
    const char* says;
  };
  const Case cases[] = {
      {"no gate", [](pb::Task* t) { t->clear_sim_gate(); }, "no sim-gate"},
      {"not passed", [](pb::Task* t) { t->mutable_sim_gate()->set_passed(false); }, "did not pass"},
      {"other gains", [](pb::Task* t) { t->mutable_sim_gate()->set_gains(2, 121.0); },
       "other gains"},
      {"other speed", [](pb::Task* t) { t->mutable_sim_gate()->set_speed(0.5); }, "another speed"},
      {"a 7 s gate for a 20 s trial",
       [](pb::Task* t) { t->mutable_episode()->set_duration_s(20.0); }, "episode.duration_s"},
      {"other fall rule", [](pb::Task* t) { t->mutable_episode()->set_min_hip_height_m(0.22); },
       "episode.min_hip_height_m"},
      {"other stall rule", [](pb::Task* t) { t->mutable_episode()->set_stall_time_s(2.0); },
       "episode.stall_time_s"},
      {"orbit gate", [](pb::Task* t) { t->mutable_sim_gate()->set_start(pb::START_ORBIT); },
       "start"},
      {"other gait library",
       [](pb::Task* t) { t->mutable_sim_gate()->set_gait_library("0123456789abcdef"); },
       "gait library"},
      {"other model",
       [](pb::Task* t) { t->mutable_sim_gate()->mutable_model()->set_main_body_mass(5.0); },
       "another model"},
      {"task for another model", [](pb::Task* t) { t->mutable_model()->set_main_body_mass(5.0); },
       "task.model"},
      {"no scenarios", [](pb::Task* t) { t->mutable_sim_gate()->set_scenarios(0); },
       "held-out scenarios"},
      {"lower walking share", [](pb::Task* t) { t->mutable_sim_gate()->set_min_walking(0.5); },
       "walking share"},
      {"narrowed robustness",
       [](pb::Task* t) {
         t->mutable_sim_gate()->mutable_robustness()->mutable_friction()->set_min(-1.0);
       },
       "robustness"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    pb::Task t = good;
    c.forge(&t);
    const GateVerdict v = gate.Check(t);
    EXPECT_FALSE(v.passed);
    EXPECT_NE(v.refusal.find(c.says), std::string::npos) << v.refusal;
  }
  EXPECT_EQ(gate.gates_simulated(), 0);
  EXPECT_EQ(gate.episodes(), 0);
}

}  // namespace
}  // namespace ramone::robot

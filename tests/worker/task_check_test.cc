#include "worker/task_check.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "control/gait_design.h"
#include "sim/model_params.h"

namespace ramone::worker {
namespace {

pb::Task EpisodeTask() {
  pb::Task t;
  t.set_objective(pb::OBJECTIVE_EPISODE);
  for (double v : control::GainValues(control::HandTunedGains())) t.add_x(v);
  t.set_speed(0.4);
  control::EpisodeParams episode;
  episode.duration_s = 2.0;
  *t.mutable_episode() = control::ToTaskProto(episode);
  *t.mutable_model() = sim::ToProto(sim::ModelParams{});
  return t;
}

constexpr TaskKinds kSim{.gait_design = true, .codesign = true};

// What CheckTask throws for `task`, "" when it accepts it.
std::string Refusal(const pb::Task& task, const TaskKinds& kinds) {
  try {
    CheckTask(task, kinds);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(TaskCheck, AnEpisodeTaskGivesItsGainsAndResolvedEpisode) {
  for (const TaskKinds& kinds : {TaskKinds{}, kSim}) {
    const CheckedTask c = CheckTask(EpisodeTask(), kinds);
    EXPECT_EQ(control::GainValues(c.gains), control::GainValues(control::HandTunedGains()));
    EXPECT_EQ(c.episode.duration_s, 2.0);
  }
}

// Each rule names what is wrong, in the words the backends' tests and logs rely on.
TEST(TaskCheck, EachRuleRefusesWithItsField) {
  pb::Task t = EpisodeTask();
  t.set_objective(pb::OBJECTIVE_SPHERE);
  EXPECT_EQ(Refusal(t, {}), "task.objective OBJECTIVE_SPHERE is not OBJECTIVE_EPISODE");
  EXPECT_EQ(Refusal(t, kSim),
            "task.objective OBJECTIVE_SPHERE is not OBJECTIVE_EPISODE or OBJECTIVE_GAIT_DESIGN");
  t.set_objective(pb::OBJECTIVE_GAIT_DESIGN);
  EXPECT_NE(Refusal(t, {}).find("is not OBJECTIVE_EPISODE"), std::string::npos);

  t = EpisodeTask();
  t.set_speed(5.0);
  EXPECT_NE(Refusal(t, {}).find("task.speed = 5"), std::string::npos) << Refusal(t, {});

  t = EpisodeTask();
  t.add_x(1.0);
  EXPECT_EQ(Refusal(t, {}), "task.x must hold the four gains");
  t = EpisodeTask();
  t.set_x(0, -0.1);
  EXPECT_NE(Refusal(t, kSim).find("gain k_fc"), std::string::npos) << Refusal(t, kSim);

  t = EpisodeTask();
  t.mutable_episode()->clear_stall_time_s();
  EXPECT_NE(Refusal(t, {}).find("task.episode.stall_time_s is not set"), std::string::npos)
      << Refusal(t, {});
}

TEST(TaskCheck, CoDesignAndGaitDesignOnlyWhereTheBackendRunsThem) {
  pb::Task t = EpisodeTask();
  t.mutable_codesign()->add_parameters("step_length");
  t.mutable_codesign()->add_parameters("pitch");
  EXPECT_EQ(Refusal(t, {}), "task.codesign is set: this backend does not co-design");
  EXPECT_EQ(Refusal(t, kSim), "task.x must hold the four gains and 2 design scales");
  t.add_x(0.95);
  t.add_x(1.1);
  EXPECT_EQ(Refusal(t, kSim), "");
  EXPECT_EQ(CheckTask(t, kSim).gains.k_hip, control::HandTunedGains().k_hip);
  t.set_x(3, -1.0);  // the gains in front of the scales are checked too
  EXPECT_NE(Refusal(t, kSim).find("gain k_knee"), std::string::npos) << Refusal(t, kSim);

  pb::Task d = EpisodeTask();
  d.set_objective(pb::OBJECTIVE_GAIT_DESIGN);
  EXPECT_EQ(Refusal(d, kSim), "task.x must hold the " + std::to_string(control::kDesignDim) +
                                  " gait design parameters");
  d.clear_x();
  for (int i = 0; i < control::kDesignDim; ++i) d.add_x(0.5);
  EXPECT_EQ(Refusal(d, kSim), "");
  d.mutable_codesign()->add_parameters("pitch");
  EXPECT_EQ(Refusal(d, kSim), "task.codesign: a gait design task does not co-design");
}

TEST(TaskCheck, DesignGainsOnlyWithCoDesignAndAsFourGains) {
  pb::Task t = EpisodeTask();
  t.add_design_gains(0.1);
  EXPECT_EQ(Refusal(t, kSim), "task.design_gains is set without task.codesign");
  t.mutable_codesign()->add_parameters("pitch");
  t.add_x(1.0);
  EXPECT_EQ(Refusal(t, kSim), "task.design_gains must hold the four gains");
  t.clear_design_gains();
  for (double v : {0.2, 0.3, 150.0, 160.0}) t.add_design_gains(v);
  EXPECT_EQ(Refusal(t, kSim), "");
  const CheckedTask c = CheckTask(t, kSim);
  EXPECT_EQ(c.design_gains.k_hip, 150.0);
  EXPECT_EQ(c.gains.k_hip, control::HandTunedGains().k_hip);  // the episode's are x's
  t.clear_design_gains();
  EXPECT_EQ(CheckTask(t, kSim).design_gains.k_knee, control::HandTunedGains().k_knee);
  // Out of the range table, or of a gain's range.
  for (double v : {0.2, 0.3, 150.0, 1e9}) t.add_design_gains(v);
  EXPECT_NE(Refusal(t, kSim).find("design_gains"), std::string::npos) << Refusal(t, kSim);
  t.set_design_gains(3, std::nan(""));
  EXPECT_NE(Refusal(t, kSim).find("design_gains"), std::string::npos) << Refusal(t, kSim);
}

}  // namespace
}  // namespace ramone::worker

#include "worker/sim_backend.h"

#include <gtest/gtest.h>

#include <cmath>

#include "control/gait_design.h"
#include "control/hzd_controller.h"

namespace ramone::worker {
namespace {

std::shared_ptr<const control::GaitLibrary> Library(const sim::ModelParams& model) {
  pb::GaitLibrary lib;
  *lib.add_gaits() = control::DesignGait(model, control::DefaultDesign(0.4), 0.4);
  return std::make_shared<const control::GaitLibrary>(lib);
}

pb::Task EpisodeTask(const control::Gains& g, double speed) {
  pb::Task t;
  t.set_task_id(5);
  t.set_objective(pb::OBJECTIVE_EPISODE);
  for (double v : {g.k_fc, g.k_fp, g.k_hip, g.k_knee}) t.add_x(v);
  t.set_speed(speed);
  t.mutable_episode()->set_duration_s(2.0);
  return t;
}

TEST(SimBackendTest, ZeroGainsFallAndEpisodesRepeatExactly) {
  const sim::ModelParams model;
  SimBackend backend(model, Library(model));
  EXPECT_EQ(backend.kind(), pb::BACKEND_SIM);
  // Limp motors: the robot collapses, a result with the fall cost, not an error.
  const pb::Result limp = backend.Evaluate(EpisodeTask({0, 0, 0, 0}, 0.4));
  ASSERT_TRUE(limp.error().empty()) << limp.error();
  EXPECT_TRUE(limp.episode().fell());
  EXPECT_FALSE(limp.episode().walking());
  EXPECT_GE(limp.cost(), 100.0);
  EXPECT_EQ(limp.cost(), limp.episode().cost());
  EXPECT_EQ(limp.task_id(), 5u);
  // The same task on the reused model gives the same result, before and after another episode.
  const pb::Task hand = EpisodeTask(control::HandTunedGains(), 0.4);
  const pb::Result a = backend.Evaluate(hand);
  const pb::Result b = backend.Evaluate(EpisodeTask({0.3, 0.2, 200, 60}, 0.4));
  const pb::Result c = backend.Evaluate(hand);
  ASSERT_TRUE(a.error().empty()) << a.error();
  EXPECT_TRUE(std::isfinite(a.cost()));
  EXPECT_EQ(a.cost(), c.cost());
  EXPECT_EQ(a.episode().sim_time(), c.episode().sim_time());
  EXPECT_EQ(a.episode().steps(), c.episode().steps());
  EXPECT_GT(a.wall_time(), 0.0);
  (void)b;
}

TEST(SimBackendTest, TasksItCannotRunComeBackAsErrors) {
  const sim::ModelParams model;
  SimBackend backend(model, Library(model));
  pb::Task t = EpisodeTask(control::HandTunedGains(), 0.4);
  t.set_objective(pb::OBJECTIVE_SPHERE);
  EXPECT_FALSE(backend.Evaluate(t).error().empty());
  t = EpisodeTask(control::HandTunedGains(), 0.4);
  t.add_x(1.0);
  EXPECT_FALSE(backend.Evaluate(t).error().empty());
  t = EpisodeTask({-0.1, 0.1, 100, 100}, 0.4);
  EXPECT_NE(backend.Evaluate(t).error().find("k_fc"), std::string::npos);
  t = EpisodeTask(control::HandTunedGains(), 0.0);
  EXPECT_NE(backend.Evaluate(t).error().find("task.speed"), std::string::npos);
  t = EpisodeTask(control::HandTunedGains(), 0.4);
  t.mutable_episode()->set_duration_s(-1);
  const pb::Result r = backend.Evaluate(t);
  EXPECT_FALSE(r.error().empty());
  EXPECT_TRUE(std::isinf(r.cost()));
  EXPECT_FALSE(r.has_episode());
}

}  // namespace
}  // namespace ramone::worker

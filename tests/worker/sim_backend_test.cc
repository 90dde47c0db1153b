#include "worker/sim_backend.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <thread>
#include <vector>

#include "control/codesign.h"
#include "control/design_objective.h"
#include "control/disturbance.h"
#include "control/episode.h"
#include "control/episode_params.h"
#include "control/gains.h"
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
  control::EpisodeParams episode;
  episode.duration_s = 2.0;
  *t.mutable_episode() = control::ToTaskProto(episode);  // resolved, as the coordinator sends it
  *t.mutable_model() = sim::ToProto(sim::ModelParams{});
  return t;
}

TEST(SimBackendTest, ZeroGainsFallAndEpisodesRepeatExactly) {
  const sim::ModelParams model;
  SimBackend backend(Library(model));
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

TEST(SimBackendTest, BackendsOnTwoThreadsMatchOneThread) {
  // Each backend built and stepped on its own thread, at the same time, as LocalEvaluator does.
  const sim::ModelParams model;
  const auto gaits = Library(model);
  const std::vector<control::Gains> gains = {
      control::HandTunedGains(), {0.2, 0.3, 150, 90}, {0.05, 0.05, 300, 200}, {0.4, 0.1, 80, 140}};
  std::vector<double> sequential;
  {
    SimBackend backend(gaits);
    for (const auto& g : gains) sequential.push_back(backend.Evaluate(EpisodeTask(g, 0.4)).cost());
  }
  std::vector<double> parallel(gains.size());
  auto work = [&](std::size_t first) {
    SimBackend backend(gaits);
    for (std::size_t i = first; i < gains.size(); i += 2) {
      parallel[i] = backend.Evaluate(EpisodeTask(gains[i], 0.4)).cost();
    }
  };
  std::thread a(work, 0), b(work, 1);
  a.join();
  b.join();
  EXPECT_EQ(parallel, sequential);
}

TEST(SimBackendTest, TasksItCannotRunComeBackAsErrors) {
  const sim::ModelParams model;
  SimBackend backend(Library(model));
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
  // No model: refused, never run on a default of the worker's.
  t = EpisodeTask(control::HandTunedGains(), 0.4);
  t.clear_model();
  EXPECT_NE(backend.Evaluate(t).error().find("task.model"), std::string::npos);
  // An episode the coordinator did not resolve: refused, the worker fills in no default.
  t = EpisodeTask(control::HandTunedGains(), 0.4);
  t.mutable_episode()->clear_stall_time_s();
  EXPECT_NE(backend.Evaluate(t).error().find("task.episode.stall_time_s is not set"),
            std::string::npos)
      << backend.Evaluate(t).error();
  t = EpisodeTask(control::HandTunedGains(), 0.4);
  t.mutable_model()->set_shank_mass(-1.0);
  EXPECT_NE(backend.Evaluate(t).error().find("shank_mass"), std::string::npos);
  // The range table and its cross-field rules (wire::CheckTask): a step outside the physics
  // tests' range, a control period that is no whole number of the scenario's step, a speed
  // past the one speed bound.
  t = EpisodeTask(control::HandTunedGains(), 0.4);
  t.mutable_model()->set_time_step(1e6);
  EXPECT_NE(backend.Evaluate(t).error().find("task.model.time_step = 1000000"), std::string::npos)
      << backend.Evaluate(t).error();
  t = EpisodeTask(control::HandTunedGains(), 0.4);
  t.mutable_episode()->set_control_period_s(0.001);
  t.mutable_scenario()->set_time_step(0.0004);
  EXPECT_NE(backend.Evaluate(t).error().find("task.scenario.time_step"), std::string::npos)
      << backend.Evaluate(t).error();
  t = EpisodeTask(control::HandTunedGains(), 5.0);
  EXPECT_NE(backend.Evaluate(t).error().find("task.speed = 5"), std::string::npos)
      << backend.Evaluate(t).error();
}

TEST(SimBackendTest, ATaskOfAnotherGaitLibraryIsRefused) {
  const auto lib = Library(sim::ModelParams{});
  SimBackend backend(lib);
  pb::Task t = EpisodeTask(control::HandTunedGains(), 0.4);
  t.set_gait_library(lib->content_hash());
  const pb::Result same = backend.Evaluate(t);
  EXPECT_TRUE(same.error().empty()) << same.error();
  t.set_gait_library("fnv1a64:0000000000000000");
  const pb::Result other = backend.Evaluate(t);
  EXPECT_NE(other.error().find("gait_library"), std::string::npos) << other.error();
  EXPECT_TRUE(std::isinf(other.cost()));
  // The hash is the library's content: the same gaits give the same hash, another gait another.
  EXPECT_EQ(Library(sim::ModelParams{})->content_hash(), lib->content_hash());
  pb::GaitLibrary changed = lib->proto();
  changed.mutable_gaits(0)->set_step_length(changed.gaits(0).step_length() * 1.01);
  EXPECT_NE(control::GaitLibraryHash(changed), lib->content_hash());
  EXPECT_EQ(lib->content_hash().rfind("fnv1a64:", 0), 0u);
  EXPECT_EQ(lib->content_hash().size(), 8u + 16u);
}

TEST(SimBackendTest, RunsTheTasksModelAndBuildsEachModelOnce) {
  const sim::ModelParams model;
  SimBackend backend(Library(model), 2);
  const pb::Task base = EpisodeTask(control::HandTunedGains(), 0.4);
  pb::Task heavy = base;
  heavy.mutable_model()->set_main_body_mass(9.0);
  pb::Task sparse = base;  // the same model with only one field given: the same Simulation
  sparse.clear_model();
  sparse.mutable_model()->set_friction(model.friction);

  const pb::Result a = backend.Evaluate(base);
  const pb::Result h = backend.Evaluate(heavy);
  const pb::Result a2 = backend.Evaluate(base);
  const pb::Result s = backend.Evaluate(sparse);
  ASSERT_TRUE(a.error().empty() && h.error().empty() && s.error().empty());
  EXPECT_EQ(backend.builds(), 2);  // no rebuild while the model is unchanged
  EXPECT_EQ(backend.models(), 2u);
  EXPECT_EQ(a.cost(), a2.cost());
  EXPECT_EQ(a.cost(), s.cost());
  EXPECT_NE(a.cost(), h.cost());  // the heavier robot is really simulated
  // A fresh backend on the heavy model alone agrees: the model, not the history, decides.
  SimBackend fresh(Library(model));
  EXPECT_EQ(fresh.Evaluate(heavy).cost(), h.cost());
  // A third model evicts the least recently used one (at most 2 held).
  pb::Task light = base;
  light.mutable_model()->set_main_body_mass(5.0);
  ASSERT_TRUE(backend.Evaluate(light).error().empty());
  EXPECT_EQ(backend.models(), 2u);
  EXPECT_EQ(backend.builds(), 3);
  EXPECT_EQ(backend.Evaluate(base).cost(), a.cost());  // base was used last before light: kept
  EXPECT_EQ(backend.builds(), 3);
  EXPECT_EQ(backend.Evaluate(heavy).cost(), h.cost());  // heavy was evicted: rebuilt, same result
  EXPECT_EQ(backend.builds(), 4);
}

// Two scenarios that perturb every model field a scenario can (mass, ground, friction, step).
std::vector<pb::Scenario> TwoScenarios() {
  pb::Scenario a;
  a.set_main_body_mass_scale(1.03);
  a.set_ground_stiffness_scale(0.5);
  a.set_ground_damping_scale(1.5);
  a.set_friction(0.7);
  a.set_time_step(0.00025);
  a.set_initial_speed_scale(0.95);
  a.set_push_time(0.5);
  a.set_push_duration(0.05);
  a.set_push_force(5);
  pb::Scenario b;
  b.set_main_body_mass_scale(0.97);
  b.set_ground_stiffness_scale(2.0);
  b.set_friction(0.9);
  b.set_time_step(0.0005);
  b.set_encoder_noise(0.0005);
  b.set_noise_seed(11);
  return {a, b};
}

// An episode's bytes without its wall time: what the physics decided.
std::string Physics(pb::EpisodeResult e) {
  e.clear_wall_time();
  return e.SerializeAsString();
}

// A scenario's world is built once per backend and reused; the episode on the reused world,
// after other scenarios, gains and the nominal model ran, is the episode of a world built for
// it alone, bit for bit.
TEST(SimBackendTest, ScenarioWorldsAreBuiltOnceAndReusedBitIdentically) {
  const sim::ModelParams model;
  const auto lib = Library(model);
  SimBackend backend(lib);
  const std::vector<pb::Scenario> scenarios = TwoScenarios();
  auto task = [](const control::Gains& g, const pb::Scenario* sc) {
    pb::Task t = EpisodeTask(g, 0.4);
    if (sc != nullptr) *t.mutable_scenario() = *sc;
    return t;
  };
  const control::Gains hand = control::HandTunedGains();
  const control::Gains other{0.3, 0.2, 200, 60};
  const pb::Result first = backend.Evaluate(task(hand, &scenarios[0]));
  ASSERT_TRUE(first.error().empty()) << first.error();
  EXPECT_EQ(backend.builds(), 2);  // the task's model and the scenario's
  for (const pb::Task& t : {task(other, &scenarios[0]), task(hand, &scenarios[1]),
                            task(hand, nullptr), task(other, &scenarios[1])}) {
    const pb::Result r = backend.Evaluate(t);
    ASSERT_TRUE(r.error().empty()) << r.error();
  }
  const pb::Result again = backend.Evaluate(task(hand, &scenarios[0]));
  EXPECT_EQ(backend.builds(), 3);
  EXPECT_EQ(backend.models(), 1u);
  EXPECT_EQ(backend.scenario_models(), 2u);
  EXPECT_EQ(Physics(again.episode()), Physics(first.episode()));
  EXPECT_EQ(again.cost(), first.cost());

  // A world of its own, as every scenario task had before the cache.
  sim::Simulation fresh(control::ModelForScenario(model, scenarios[0]));
  const pb::EpisodeResult direct = control::RunEpisode(
      &fresh, *lib, hand, 0.4, control::FromTaskProto(task(hand, nullptr).episode()),
      control::DisturbanceFromScenario(scenarios[0]));
  EXPECT_EQ(Physics(direct), Physics(first.episode()));
  EXPECT_EQ(direct.cost(), first.cost());

  // At most max_scenario_models scenario worlds; the task's model is never the one dropped.
  SimBackend small(lib, 8, 1);
  for (const pb::Scenario& sc : {scenarios[0], scenarios[1], scenarios[0]}) {
    ASSERT_TRUE(small.Evaluate(task(hand, &sc)).error().empty());
  }
  EXPECT_EQ(small.builds(), 4);
  EXPECT_EQ(small.models(), 1u);
  EXPECT_EQ(small.scenario_models(), 1u);
  EXPECT_EQ(Physics(small.Evaluate(task(hand, &scenarios[0])).episode()), Physics(first.episode()));
}

pb::Task DesignTask(const pb::GaitDesign& d, double speed) {
  pb::Task t = EpisodeTask(control::HandTunedGains(), speed);
  t.set_objective(pb::OBJECTIVE_GAIT_DESIGN);
  t.clear_x();
  for (double u : control::DesignToUnit(d, speed)) t.add_x(u);
  pb::GaitDesignConfig* g = t.mutable_gait_design();
  for (double v : control::GainValues(control::HandTunedGains())) g->add_gains(v);
  g->set_not_walking_penalty(50);
  g->set_min_clearance_m(0.025);
  g->set_clearance_penalty(1000);
  return t;
}

// A gait design task runs the designed gait, not the library's: its cost is the design score
// of the same gait run directly. A task naming another library is refused.
TEST(SimBackendTest, GaitDesignTasksScoreTheDesignedGait) {
  const sim::ModelParams model;
  SimBackend backend(Library(model));
  const pb::GaitDesign d = control::DefaultDesign(0.5);
  pb::Task t = DesignTask(d, 0.5);
  pb::Task other_library = t;
  other_library.set_gait_library("fnv1a64:0000000000000001");
  EXPECT_NE(backend.Evaluate(other_library).error().find("task.gait_library"), std::string::npos);
  const pb::Result r = backend.Evaluate(t);
  ASSERT_TRUE(r.error().empty()) << r.error();
  ASSERT_TRUE(r.has_episode());
  EXPECT_TRUE(r.infeasible().empty());
  sim::Simulation sim(model);
  const pb::GaitDesign sent =
      control::DesignFromUnit(std::vector<double>(t.x().begin(), t.x().end()), 0.5);
  const control::DesignScore direct =
      control::ScoreGait(&sim, control::GaitFromProto(control::DesignGait(model, sent, 0.5)), 0.5,
                         control::FromTaskProto(t.episode()), control::Disturbance{},
                         control::ScoringFromProto(t.gait_design()));
  EXPECT_EQ(r.cost(), direct.score);
  EXPECT_EQ(r.clearance_m(), direct.clearance);
  EXPECT_EQ(r.episode().steps(), direct.episode.steps());

  // A design that cannot be built is a result: the infeasible cost and why, no episode.
  pb::GaitDesign unreachable = d;
  unreachable.set_step_length(0.9);  // beyond the legs' reach
  pb::Task far = DesignTask(unreachable, 0.5);
  const pb::Result bad = backend.Evaluate(far);
  EXPECT_TRUE(bad.error().empty()) << bad.error();
  EXPECT_FALSE(bad.has_episode());
  EXPECT_EQ(bad.cost(), 1e6);
  EXPECT_NE(bad.infeasible().find("step_length"), std::string::npos) << bad.infeasible();

  // What the backend cannot run at all is an error.
  pb::Task short_x = t;
  short_x.mutable_x()->RemoveLast();
  EXPECT_NE(backend.Evaluate(short_x).error().find("10 gait design parameters"), std::string::npos);
  pb::Task no_scoring = t;
  no_scoring.clear_gait_design();
  EXPECT_NE(backend.Evaluate(no_scoring).error().find("task.gait_design"), std::string::npos);
}

// A co-design task: the hand-tuned gains and scales of step length and pitch.
pb::Task CodesignTask(double step_scale, double pitch_scale, double speed) {
  pb::Task t = EpisodeTask(control::HandTunedGains(), speed);
  t.add_x(step_scale);
  t.add_x(pitch_scale);
  t.mutable_codesign()->add_parameters("step_length");
  t.mutable_codesign()->add_parameters("pitch");
  return t;
}

TEST(SimBackendTest, CodesignTasksScoreWhatADirectRunScores) {
  const sim::ModelParams model;
  const auto lib = Library(model);
  SimBackend backend(lib);
  pb::Task t = CodesignTask(0.95, 1.1, 0.4);
  pb::Scenario sc;
  sc.set_main_body_mass_scale(1.03);
  sc.set_initial_speed_scale(0.95);
  sc.set_push_time(0.5);
  sc.set_push_duration(0.05);
  sc.set_push_force(5);
  *t.mutable_scenario() = sc;
  const pb::Result r = backend.Evaluate(t);
  ASSERT_TRUE(r.error().empty()) << r.error();
  ASSERT_TRUE(r.has_episode());

  // Directly: the scaled design's gait on the nominal model, then the scenario's episode.
  pb::CodesignConfig cc;
  cc.add_parameters("step_length");
  cc.add_parameters("pitch");
  const pb::GaitDesign design = control::ScaledDesign(lib->ForSpeed(0.4).proto.design(), cc,
                                                      std::vector<double>{0.95, 1.1}, {});
  EXPECT_DOUBLE_EQ(design.step_length(), 0.95 * lib->ForSpeed(0.4).proto.design().step_length());
  sim::Simulation nominal(model);
  const control::EpisodeParams params = control::FromTaskProto(t.episode());
  const control::Gait gait = control::GaitFromProto(
      control::CodesignGait(&nominal, design, control::HandTunedGains(), 0.4, params));
  sim::Simulation perturbed(control::ModelForScenario(model, sc));
  const pb::EpisodeResult direct =
      control::RunEpisode(&perturbed, gait, control::HandTunedGains(), 0.4, params,
                          control::DisturbanceFromScenario(sc));
  EXPECT_EQ(r.cost(), direct.cost());
  EXPECT_EQ(r.episode().steps(), direct.steps());
  EXPECT_EQ(r.episode().mean_speed(), direct.mean_speed());
  // Another scale is another gait, another result; the first again is the first (the cache).
  const pb::Result other = backend.Evaluate(CodesignTask(1.05, 1.1, 0.4));
  ASSERT_TRUE(other.error().empty()) << other.error();
  EXPECT_NE(other.episode().distance_m(), r.episode().distance_m());
  EXPECT_EQ(backend.Evaluate(t).cost(), r.cost());

  // A design that cannot be built is a result; a point of the wrong size is an error.
  const pb::Result far = backend.Evaluate(CodesignTask(20.0, 1.0, 0.4));
  EXPECT_TRUE(far.error().empty()) << far.error();
  EXPECT_EQ(far.cost(), 1e6);
  EXPECT_FALSE(far.infeasible().empty());
  pb::Task short_x = t;
  short_x.mutable_x()->RemoveLast();
  EXPECT_NE(backend.Evaluate(short_x).error().find("2 design scales"), std::string::npos);
  pb::Task bad_name = t;
  bad_name.mutable_codesign()->set_parameters(1, "lean");
  EXPECT_NE(backend.Evaluate(bad_name).error().find("codesign.parameters[1]"), std::string::npos);

  // Design gains: the gait's orbit is found with them, the episode runs x's gains. The same
  // gains as x's change nothing; x's k_hip changed with the design gains kept is the first
  // task's gait run with the changed gain.
  pb::Task same = t;
  for (double v : control::GainValues(control::HandTunedGains())) same.add_design_gains(v);
  EXPECT_EQ(backend.Evaluate(same).cost(), r.cost());
  control::Gains changed = control::HandTunedGains();
  changed.k_hip *= 0.95;
  pb::Task kept = same;
  kept.set_x(2, changed.k_hip);
  const pb::Result on_gait = backend.Evaluate(kept);
  ASSERT_TRUE(on_gait.error().empty()) << on_gait.error();
  const pb::EpisodeResult direct_changed = control::RunEpisode(
      &perturbed, gait, changed, 0.4, params, control::DisturbanceFromScenario(sc));
  EXPECT_EQ(on_gait.cost(), direct_changed.cost());
  EXPECT_EQ(on_gait.episode().distance_m(), direct_changed.distance_m());
}

TEST(SimBackendTest, ATaskCarryingALibraryRunsOnIt) {
  const sim::ModelParams model;
  SimBackend backend(Library(model));
  // Another library: the 0.3 m/s design's gait.
  pb::GaitLibrary other;
  *other.add_gaits() = control::DesignGait(model, control::DefaultDesign(0.3), 0.3);
  const std::string hash = control::GaitLibraryHash(other);
  pb::Task t = EpisodeTask(control::HandTunedGains(), 0.3);
  *t.mutable_library() = other;
  t.set_gait_library(hash);
  const pb::Result r = backend.Evaluate(t);
  ASSERT_TRUE(r.error().empty()) << r.error();
  sim::Simulation sim(model);
  const pb::EpisodeResult direct =
      control::RunEpisode(&sim, control::GaitLibrary(other), control::HandTunedGains(), 0.3,
                          control::FromTaskProto(t.episode()));
  EXPECT_EQ(r.cost(), direct.cost());
  const pb::Result built_in = backend.Evaluate(EpisodeTask(control::HandTunedGains(), 0.3));
  EXPECT_NE(built_in.episode().distance_m(), r.episode().distance_m());
  // The library's hash must be the task's.
  t.set_gait_library("fnv1a64:0000000000000002");
  EXPECT_NE(backend.Evaluate(t).error().find("task.library"), std::string::npos);
}

}  // namespace
}  // namespace ramone::worker

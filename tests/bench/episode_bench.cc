// One 7 s episode at 0.4 m/s with the hand-tuned gains (target: < 0.25 s wall time on one
// core), the same 14000 physics steps alone, and the controller alone: the controller's and
// the bookkeeping's share is Episode7s - Physics7s (target: at most 20 % of Physics7s). Then a
// robust candidate as a worker's sim backend runs it: one generation's scenario tasks in a row
// on one backend, as every candidate of a generation comes to a worker's slot.
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>
#include <vector>

#include "control/episode.h"
#include "control/episode_params.h"
#include "control/gains.h"
#include "control/gait_library.h"
#include "control/hzd_controller.h"
#include "control/scenario.h"
#include "control/sim_robot.h"
#include "sim/simulation.h"
#include "worker/sim_backend.h"

namespace {

using ramone::control::DefaultGaitLibrary;

void BM_Episode7s(benchmark::State& state) {
  ramone::sim::Simulation sim{ramone::sim::ModelParams{}};
  const auto& gait = DefaultGaitLibrary().ForSpeed(0.4);
  const auto params = ramone::control::ResolveEpisodeParams({});
  int steps = 0;
  for (auto _ : state) {
    const auto r =
        ramone::control::RunEpisode(&sim, gait, ramone::control::HandTunedGains(), 0.4, params);
    steps = r.steps();
    benchmark::DoNotOptimize(r.cost());
  }
  state.counters["steps"] = steps;
}
BENCHMARK(BM_Episode7s)->Unit(benchmark::kMillisecond);

// Physics alone: the same 14000 steps from the same start with the episode's own motor
// commands replayed open loop (the sim is deterministic, so the trajectory is the same).
void BM_Physics7s(benchmark::State& state) {
  ramone::sim::Simulation sim{ramone::sim::ModelParams{}};
  const auto& gait = DefaultGaitLibrary().ForSpeed(0.4);
  std::vector<ramone::sim::ActuatorArray> commands;
  commands.reserve(14000);
  ramone::control::EpisodeHooks hooks;
  hooks.user = &commands;
  hooks.override_commands = [](void* user, const ramone::control::Sensors&, int,
                               ramone::sim::ActuatorArray* u) {
    static_cast<std::vector<ramone::sim::ActuatorArray>*>(user)->push_back(*u);
  };
  ramone::control::RunEpisode(&sim, gait, ramone::control::HandTunedGains(), 0.4,
                              ramone::control::ResolveEpisodeParams({}), hooks);
  double x = 0.0;
  for (auto _ : state) {
    sim.Reset(ramone::control::InitialRobotState(sim.params(), gait, 0));
    for (const auto& u : commands) benchmark::DoNotOptimize(sim.Step(u));
    x = sim.sensors().q.x;
  }
  state.counters["steps"] = static_cast<double>(commands.size());
  state.counters["x_end"] = x;
}
BENCHMARK(BM_Physics7s)->Unit(benchmark::kMillisecond);

// The controller alone on the sensors of a real step, 14000 times.
void BM_Controller14000(benchmark::State& state) {
  ramone::sim::Simulation sim{ramone::sim::ModelParams{}};
  const auto& gait = DefaultGaitLibrary().ForSpeed(0.4);
  sim.Reset(ramone::control::InitialRobotState(sim.params(), gait, 0));
  ramone::control::SimRobot robot(&sim);
  robot.Init();
  robot.Enable();
  ramone::control::Sensors sensors;
  robot.Read(&sensors);
  ramone::control::HzdController c(sim.params(), gait, ramone::control::HandTunedGains(), 0.4);
  c.Reset(sensors, 0);
  ramone::sim::ActuatorArray u{};
  for (auto _ : state) {
    for (int i = 0; i < 14000; ++i) {
      c.Update(sensors, &u);
      benchmark::DoNotOptimize(u);
    }
  }
}
BENCHMARK(BM_Controller14000)->Unit(benchmark::kMillisecond);

// Building the model's world alone (what a task with a world of its own pays before stepping).
void BM_BuildWorld(benchmark::State& state) {
  const ramone::sim::ModelParams model;
  for (auto _ : state) {
    ramone::sim::Simulation sim{model};
    benchmark::DoNotOptimize(sim.params().time_step);
  }
}
BENCHMARK(BM_BuildWorld)->Unit(benchmark::kMicrosecond);

// One robust candidate: the hand-tuned gains at 0.4 m/s on the 12 scenarios of generation 1
// under the default robustness settings (control::ResolveRobustness), 7 s episodes, each a task
// through worker::SimBackend::Evaluate on one backend kept across iterations (a worker's slot
// that runs every candidate of the generation). CPU per iteration = 12 episodes.
void BM_RobustCandidate12(benchmark::State& state) {
  namespace control = ramone::control;
  namespace pb = ramone::pb;
  constexpr int kScenarios = 12;
  const pb::RobustnessConfig robustness = control::ResolveRobustness({});
  const std::vector<pb::Scenario> scenarios =
      control::DrawScenarios(robustness, 1, 0.4, 1, kScenarios, control::ScenarioStream::kTraining);
  std::vector<pb::Task> tasks;
  for (int i = 0; i < kScenarios; ++i) {
    pb::Task t;
    t.set_task_id(static_cast<std::uint64_t>(i) + 1);
    t.set_objective(pb::OBJECTIVE_EPISODE);
    for (double v : control::GainValues(control::HandTunedGains())) t.add_x(v);
    t.set_speed(0.4);
    *t.mutable_episode() = control::ToTaskProto(control::ResolveEpisodeParams({}));
    *t.mutable_model() = ramone::sim::ToProto(ramone::sim::ModelParams{});
    *t.mutable_scenario() = scenarios[static_cast<std::size_t>(i)];
    tasks.push_back(t);
  }
  ramone::worker::SimBackend backend(
      std::make_shared<const control::GaitLibrary>(control::DefaultGaitLibrary()));
  int walking = 0;
  for (auto _ : state) {
    walking = 0;
    for (const pb::Task& t : tasks) {
      const pb::Result r = backend.Evaluate(t);
      if (!r.error().empty()) {
        state.SkipWithError(r.error().c_str());
        return;
      }
      walking += r.episode().walking() ? 1 : 0;
      benchmark::DoNotOptimize(r.cost());
    }
  }
  state.counters["episodes"] = kScenarios;
  state.counters["walking"] = walking;
}
BENCHMARK(BM_RobustCandidate12)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();

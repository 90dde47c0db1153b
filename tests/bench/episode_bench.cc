// One 7 s episode at 0.4 m/s with the hand-tuned gains (target: < 0.25 s wall time on one
// core), the same 14000 physics steps alone, and the controller alone: the controller's and
// the bookkeeping's share is Episode7s - Physics7s (target: at most 20 % of Physics7s).
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "control/episode.h"
#include "control/gait_library.h"
#include "control/hzd_controller.h"
#include "control/sim_robot.h"
#include "sim/simulation.h"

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

}  // namespace

BENCHMARK_MAIN();

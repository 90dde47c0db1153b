// One 7 s episode at 0.4 m/s with the hand-tuned gains (target: < 0.25 s wall time on one
// core), and the same 14000 physics steps with fixed motor commands, so that the controller's
// and the bookkeeping's share shows as the difference.
#include <benchmark/benchmark.h>

#include <cmath>

#include "control/episode.h"
#include "control/gait_library.h"
#include "control/hzd_controller.h"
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

// Physics alone: the controller's first command held for the whole 7 s, from the same start.
void BM_Physics7s(benchmark::State& state) {
  ramone::sim::Simulation sim{ramone::sim::ModelParams{}};
  const auto& gait = DefaultGaitLibrary().ForSpeed(0.4);
  const long n = std::lround(7.0 / sim.params().time_step);
  for (auto _ : state) {
    sim.Reset(ramone::control::InitialRobotState(sim.params(), gait, 0));
    ramone::control::HzdController c(sim.params(), gait, ramone::control::HandTunedGains(), 0.4);
    c.Reset(sim.sensors(), 0);
    ramone::sim::ActuatorArray u{};
    c.Update(sim.sensors(), &u);
    for (long i = 0; i < n; ++i) benchmark::DoNotOptimize(sim.Step(u));
  }
}
BENCHMARK(BM_Physics7s)->Unit(benchmark::kMillisecond);

// The controller alone on the sensors of a real step, 14000 times.
void BM_Controller14000(benchmark::State& state) {
  ramone::sim::Simulation sim{ramone::sim::ModelParams{}};
  const auto& gait = DefaultGaitLibrary().ForSpeed(0.4);
  sim.Reset(ramone::control::InitialRobotState(sim.params(), gait, 0));
  ramone::control::HzdController c(sim.params(), gait, ramone::control::HandTunedGains(), 0.4);
  c.Reset(sim.sensors(), 0);
  ramone::sim::ActuatorArray u{};
  for (auto _ : state) {
    for (int i = 0; i < 14000; ++i) {
      c.Update(sim.sensors(), &u);
      benchmark::DoNotOptimize(u);
    }
  }
}
BENCHMARK(BM_Controller14000)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();

// The robot backend's control loop against the emulator (loopback UDP, real time): the cycle
// start error (how late each 1 kHz cycle began against its absolute deadline) over whole
// standing-start trials, median, p99 and max, and the overruns. A measurement, not a test:
// run by hand (docs/hardware.md has the numbers of this machine).
//   robot_loop_bench [--trials N] [--duration S] [--speed V]
// The robot backend runs each trial's sim-gate itself first: a trial too short to walk from
// standing within the speed tolerance (2 s at 0.4 m/s) is refused and measures nothing.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <cstdio>
#include <memory>
#include <thread>
#include <vector>

#include "control/episode_params.h"
#include "control/gait_library.h"
#include "control/hzd_controller.h"
#include "worker/robot/emulator.h"
#include "worker/robot_backend.h"

int main(int argc, char** argv) {
  using namespace ramone;
  int trials = 3;
  double duration = 5.0, speed = 0.4;
  CLI::App app{"control loop timing against the emulator"};
  app.add_option("--trials", trials, "trials, default 3")->check(CLI::Range(1, 100));
  app.add_option("--duration", duration, "robot seconds per trial, default 5")
      ->check(CLI::Range(0.5, 60.0));
  app.add_option("--speed", speed, "desired speed, m/s, default 0.4")->check(CLI::Range(0.1, 1.0));
  CLI11_PARSE(app, argc, argv);

  robot::EmulatorConfig ec;
  robot::Emulator emulator(ec);
  std::atomic<bool> stop{false};
  std::thread emu_thread([&] { emulator.Run(stop); });

  worker::RobotBackendOptions o;
  o.robot = {"127.0.0.1", emulator.port()};
  o.emulator = true;
  o.auto_confirm = true;
  // Timing, not walking: a short trial's walking verdict (and its gate's) asks for one step.
  o.trial_limits.min_steps = 1;
  o.trial_limits.max_duration_s = 60.0;
  o.gaits = std::make_shared<const control::GaitLibrary>(control::DefaultGaitLibrary());
  std::atomic<bool> estop{false};
  o.estop = &estop;
  o.max_trials_per_hour = 1000;
  int rc = 0;
  {
    worker::RobotBackend backend(o);
    pb::Task t;
    t.set_job_id("bench");
    t.set_objective(pb::OBJECTIVE_EPISODE);
    const control::Gains g = control::HandTunedGains();
    for (double v : {g.k_fc, g.k_fp, g.k_hip, g.k_knee}) t.add_x(v);
    t.set_speed(speed);
    control::EpisodeParams episode;
    episode.duration_s = duration;
    episode.control_period_s = 0.001;
    episode.start = pb::START_STANDING;
    episode.min_steps = 1;
    *t.mutable_episode() = control::ToTaskProto(episode);
    *t.mutable_model() = sim::ToProto(sim::ModelParams{});
    t.set_gait_library(o.gaits->content_hash());
    // The gate record for exactly this trial (the backend runs the gate again itself).
    pb::SimGate* gate = t.mutable_sim_gate();
    gate->set_passed(true);
    gate->set_speed(speed);
    for (double v : t.x()) gate->add_gains(v);
    gate->set_start(pb::START_STANDING);
    *gate->mutable_episode() = t.episode();
    gate->set_gait_library(t.gait_library());
    *gate->mutable_model() = t.model();
    gate->set_min_walking(1.0);
    std::vector<double> all;
    unsigned long long overruns = 0;
    for (int i = 0; i < trials; ++i) {
      t.set_task_id(static_cast<std::uint64_t>(i + 1));
      const pb::Result r = backend.Evaluate(t);
      const robot::CycleTiming& ct = backend.last_timing();
      std::printf(
          "trial %d: %s, %zu cycles, start error median %.1f us, p99 %.1f us, max %.1f us, %llu "
          "overruns; %d steps, CoT %.4f, speed %.3f m/s\n",
          i + 1,
          r.episode().aborted() ? ("aborted: " + r.episode().abort_reason()).c_str()
          : r.error().empty()   ? (r.episode().walking() ? "walking" : "not walking")
                                : r.error().c_str(),
          ct.start_error_s.size(), ct.Median() * 1e6, ct.Percentile(99) * 1e6, ct.Max() * 1e6,
          static_cast<unsigned long long>(ct.overruns), r.episode().steps(), r.episode().cot(),
          r.episode().mean_speed());
      all.insert(all.end(), ct.start_error_s.begin(), ct.start_error_s.end());
      overruns += ct.overruns;
    }
    if (all.empty()) {
      rc = 1;
    } else {
      std::sort(all.begin(), all.end());
      const auto at = [&](double p) {
        return all[std::min(all.size() - 1, static_cast<std::size_t>(p / 100.0 * all.size()))];
      };
      std::printf(
          "all %zu cycles: cycle start error median %.1f us, p99 %.1f us, max %.1f us, %llu "
          "overruns\n",
          all.size(), at(50) * 1e6, at(99) * 1e6, all.back() * 1e6, overruns);
    }
  }
  stop = true;
  emu_thread.join();
  return rc;
}

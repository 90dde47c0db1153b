// ramone-episode: runs one 7 s episode of the walking controller and prints its result as JSON.
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <memory>
#include <stdexcept>
#include <string>

#include "control/episode.h"
#include "control/episode_cli.h"
#include "control/gait_library.h"
#include "sim/simulation.h"
#include "sim/trace_writer.h"

namespace {

constexpr int kBadInput = 2;

// The command line's options, into *a and *trace_path.
void AddOptions(CLI::App* app, ramone::control::EpisodeArgs* a, std::string* trace_path) {
  app->add_option("--speed", a->speed, "desired speed, m/s (0.05 ... 1.5)")->required();
  app->add_option("--gains", a->gains,
                  "hand, library (a co-designed library's own), or k_fc,k_fp,k_hip,k_knee "
                  "(required unless --run gives them)");
  app->add_option("--run", a->run_dir,
                  "a finished run's directory: its best gains at --speed, with the run's episode "
                  "settings (start, start push, duration, control period), model and gait library "
                  "(its config.textproto and results.json); any other option overrides its part");
  app->add_option("--duration", a->duration, "episode length t_sim, s (default 7)");
  app->add_option("--trace", *trace_path, "write a CSV trace of the episode to this file");
  app->add_option(
         "--start", a->start,
         "orbit (on the gait's orbit, default) or standing (default with --run: the run's)")
      ->check(CLI::IsMember({"orbit", "standing"}));
  app->add_option("--control-period", a->control_period,
                  "controller period, s, a multiple of the 0.5 ms step (the robot: 0.001)");
  app->add_option("--params", a->params_path,
                  "pb.ModelParams textproto overriding the model's defaults (as ramone-drop)");
  app->add_option("--scenario", a->scenario_path,
                  "pb.Scenario textproto: run the episode under these perturbed conditions (the "
                  "robust evaluation's model and disturbance), e.g. one validation scenario");
  app->add_option("--validation-scenario", a->validation_scenario,
                  "with --run of a robust job: run its held-out validation scenario N at --speed "
                  "(0 ... validation_scenarios - 1): the episode its validation ran for the best "
                  "gains");
  app->add_option("--validation-seed", a->validation_seed,
                  "with --validation-scenario: draw scenario N for this job seed instead of the "
                  "run's, from the same distributions (a development set apart from the run's "
                  "held-out one)")
      ->needs("--validation-scenario");
  app->add_option("--start-push", a->start_push,
                  "the controller's start push, rad per unit of relative speed deficit (default 0: "
                  "off; EpisodeConfig.start_push)");
  app->add_option("--start-push-phase", a->start_push_phase, "phase by which the push fades (0.5)");
  app->add_option("--start-push-max-speed", a->start_push_max_speed,
                  "desired speed above which there is no push, m/s (default 0)");
  app->add_option("--start-lean", a->start_lean,
                  "the start push's forward lean of the main body, rad per unit of relative speed "
                  "deficit (default 0: off; EpisodeConfig.start_lean)");
  app->add_option("--step-recovery", a->step_recovery,
                  "the start push's share at every later touchdown, on that touchdown's relative "
                  "speed error (default 0: off; EpisodeConfig.step_recovery)");
  app->add_option("--foot-placement", a->foot_placement,
                  "the speed the foot placement corrects: last-step (the last step's mean, "
                  "default) or this-step (this step's so far; EpisodeConfig.foot_placement)")
      ->check(CLI::IsMember({"last-step", "this-step"}));
  app->add_option("--foot-placement-max-speed", a->foot_placement_max_speed,
                  "desired speed above which this-step's foot placement is the last step's, m/s "
                  "(default 1.5: none)");
  app->add_option("--restart-max-speed", a->restart_max_speed,
                  "desired speed up to which a walk that rolled back in double support is started "
                  "again from where its feet are, m/s (default 0: never; "
                  "EpisodeConfig.restart_max_speed)");
  app->add_option("--gait-library", a->library_path,
                  "pb.GaitLibrary textproto to run instead of the built-in library (e.g. a "
                  "co-designed one, docs/codesign.md), or built-in: the built-in one even with a "
                  "co-design --run");
}

// What the episode runs, beyond the command line: the gait library, a run's best gains.
void LogSetup(const ramone::control::EpisodeArgs& a, const ramone::control::EpisodeSetup& setup) {
  if (setup.library) {
    spdlog::info("gait library {} ({})", setup.library_source, setup.library->content_hash());
  }
  if (setup.run) {
    const ramone::control::Gains& g = setup.gains;
    spdlog::info(
        "{}'s best gains at {:g} m/s: k_fc {:.6g}, k_fp {:.6g}, k_hip {:.6g}, k_knee {:.6g}{}; "
        "{:g} s from {}, start push {:g}, lean {:g}, recovery {:g}, control period {:g} s{}",
        a.run_dir, setup.run->speed, g.k_fc, g.k_fp, g.k_hip, g.k_knee,
        a.gains.empty() ? "" : " (--gains)", setup.params.duration_s,
        setup.params.start == ramone::pb::START_STANDING ? "standing" : "the orbit",
        setup.params.start_push.gain, setup.params.start_push.lean,
        setup.params.start_push.recovery, setup.params.control_period_s,
        setup.params.foot_placement == ramone::pb::FOOT_PLACEMENT_THIS_STEP
            ? fmt::format(", foot placement on this step's speed up to {:g} m/s",
                          setup.params.foot_placement_max_speed)
            : std::string());
  }
  if (a.validation_scenario) {
    spdlog::info("validation scenario {}: {}", *a.validation_scenario,
                 setup.scenario->ShortDebugString());
  }
}

// The episode's result as one JSON object on stdout. The fall reason is one of
// control::FallReasonName's fixed phrases ("" without a fall), which need no JSON escaping.
void PrintResult(const ramone::pb::EpisodeResult& r) {
  std::printf(
      "{\"cost\": %.17g, \"fell\": %s, \"fall_time\": %.17g, \"fall_reason\": \"%s\", "
      "\"walking\": %s, \"cot\": %.17g, \"mean_speed\": %.17g, \"speed_error\": %.17g, "
      "\"steps\": %d, \"sim_time\": %.17g, \"scuffs\": %d, \"restarts\": %d, "
      "\"wall_time\": %.6f}\n",
      r.cost(), r.fell() ? "true" : "false", r.fall_time(), r.fall_reason().c_str(),
      r.walking() ? "true" : "false", r.cot(), r.mean_speed(), r.speed_error(), r.steps(),
      r.sim_time(), r.scuffs(), r.restarts(), r.wall_time());
}

}  // namespace

int main(int argc, char** argv) {
  // stdout carries exactly one JSON object; logs go to stderr.
  spdlog::set_default_logger(spdlog::stderr_color_st("ramone-episode"));
  CLI::App app{"Runs one walking episode of RAMone and prints its result as one JSON object."};
  ramone::control::EpisodeArgs a;
  std::string trace_path;
  AddOptions(&app, &a, &trace_path);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "ramone-episode: %s\n", e.what());
    return kBadInput;
  }

  // Everything is checked before anything is written: a refused command line leaves no trace
  // file behind; an unwritable --trace is bad input too.
  ramone::control::EpisodeSetup setup;
  std::unique_ptr<ramone::sim::TraceWriter> trace;
  try {
    setup = ramone::control::ResolveEpisodeArgs(a, ramone::control::DefaultGaitLibrary());
    if (!trace_path.empty()) {
      try {
        trace = std::make_unique<ramone::sim::TraceWriter>(trace_path);
      } catch (const std::exception& e) {
        throw std::invalid_argument(std::string("--trace: ") + e.what());
      }
    }
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "ramone-episode: %s\n", e.what());
    return kBadInput;
  }
  LogSetup(a, setup);

  try {
    ramone::sim::Simulation sim{setup.model};
    ramone::control::EpisodeHooks hooks;
    hooks.trace = trace.get();
    const ramone::pb::EpisodeResult r = ramone::control::RunEpisode(
        &sim, setup.library ? *setup.library : ramone::control::DefaultGaitLibrary(), setup.gains,
        setup.speed, setup.params, setup.disturbance, hooks);
    if (trace) trace->Close();
    PrintResult(r);
    if (r.fell()) spdlog::info("fell at {:.3f} s: {}", r.fall_time(), r.fall_reason());
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
  return 0;
}

// ramone-episode: runs one 7 s episode of the walking controller and prints its result as JSON.
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <exception>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "control/disturbance.h"
#include "control/episode.h"
#include "control/gait_library.h"
#include "control/hzd_controller.h"
#include "control/run_directory.h"
#include "proto/textproto.h"
#include "sim/model_params.h"
#include "sim/simulation.h"
#include "sim/trace_writer.h"

namespace {

constexpr int kBadInput = 2;

// "hand" or four comma-separated numbers k_fc,k_fp,k_hip,k_knee.
ramone::control::Gains ParseGains(const std::string& text) {
  if (text == "hand") return ramone::control::HandTunedGains();
  std::vector<double> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    std::size_t used = 0;
    double x = 0.0;
    try {
      x = std::stod(item, &used);
    } catch (const std::exception&) {
      throw std::invalid_argument("--gains: '" + item + "' is not a number");
    }
    if (used != item.size()) throw std::invalid_argument("--gains: '" + item + "' is not a number");
    v.push_back(x);
  }
  if (v.size() != 4) {
    throw std::invalid_argument("--gains: expected hand or KFC,KFP,KHIP,KKNEE (4 numbers), got " +
                                std::to_string(v.size()));
  }
  ramone::control::Gains g = ramone::control::GainsFromValues(v);
  try {
    ramone::control::ValidateGains(g);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("--gains: ") + e.what());
  }
  return g;
}

// The model of --params: its fields over `base` (the model's defaults, or a run's model).
ramone::sim::ModelParams ModelWithParamsFile(const ramone::pb::ModelParams& base,
                                             const std::string& path) {
  std::string text;
  if (!ramone::wire::ReadTextFile(path, &text)) {
    throw std::invalid_argument("--params: model params: cannot read " + path);
  }
  ramone::pb::ModelParams over;
  const std::string error = ramone::wire::ParseTextproto(text, &over);
  if (!error.empty()) {
    throw std::invalid_argument("--params: model params: cannot parse " + path + ": " + error);
  }
  ramone::pb::ModelParams merged = base;
  merged.MergeFrom(over);
  return ramone::sim::FromProto(merged);
}

}  // namespace

int main(int argc, char** argv) {
  // stdout carries exactly one JSON object; logs go to stderr.
  spdlog::set_default_logger(spdlog::stderr_color_st("ramone-episode"));
  CLI::App app{"Runs one walking episode of RAMone and prints its result as one JSON object."};
  double speed = 0.0;
  std::string gains_text;
  std::optional<double> duration;
  std::string trace_path;
  std::string start = "orbit";
  std::optional<double> control_period;
  std::string params_path;
  std::string scenario_path;
  std::optional<double> start_push, start_push_phase, start_push_max_speed;
  app.add_option("--speed", speed, "desired speed, m/s (0.05 ... 1.5)")->required();
  std::string run_dir;
  app.add_option("--gains", gains_text,
                 "hand, or k_fc,k_fp,k_hip,k_knee (required unless --run gives them)");
  app.add_option("--run", run_dir,
                 "a finished run's directory: its best gains at --speed, with the run's episode "
                 "settings (start, start push, duration, control period), model and gait library "
                 "(its config.textproto and results.json); any other option overrides its part");
  app.add_option("--duration", duration, "episode length t_sim, s (default 7)");
  app.add_option("--trace", trace_path, "write a CSV trace of the episode to this file");
  app.add_option("--start", start, "orbit (on the gait's orbit, default) or standing")
      ->check(CLI::IsMember({"orbit", "standing"}));
  app.add_option("--control-period", control_period,
                 "controller period, s, a multiple of the 0.5 ms step (the robot: 0.001)");
  app.add_option("--params", params_path,
                 "pb.ModelParams textproto overriding the model's defaults (as ramone-drop)");
  app.add_option("--scenario", scenario_path,
                 "pb.Scenario textproto: run the episode under these perturbed conditions (the "
                 "robust evaluation's model and disturbance), e.g. one validation scenario");
  app.add_option("--start-push", start_push,
                 "the controller's start push, rad per unit of relative speed deficit (default 0: "
                 "off; EpisodeConfig.start_push)");
  app.add_option("--start-push-phase", start_push_phase, "phase by which the push fades (0.5)");
  app.add_option("--start-push-max-speed", start_push_max_speed,
                 "desired speed above which there is no push, m/s (default 0)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "ramone-episode: %s\n", e.what());
    return kBadInput;
  }

  ramone::control::Gains gains;
  ramone::control::EpisodeParams params;
  ramone::sim::ModelParams model;
  ramone::pb::Scenario scenario;
  ramone::control::Disturbance disturbance;
  std::optional<ramone::control::RunInputs> run;
  try {
    if (!run_dir.empty()) {
      run = ramone::control::LoadRunInputs(run_dir, speed);
      const std::string& built_in = ramone::control::DefaultGaitLibrary().content_hash();
      if (!run->gait_library.empty() && run->gait_library != built_in) {
        throw std::invalid_argument("--run: the run used gait library " + run->gait_library +
                                    ", this build's built-in library is " + built_in);
      }
      try {
        model = ramone::sim::FromProto(run->model);
      } catch (const std::exception& e) {
        throw std::invalid_argument("--run: its model: " + std::string(e.what()));
      }
    }
    if (!params_path.empty()) {
      try {
        model = run ? ModelWithParamsFile(run->model, params_path)
                    : ramone::sim::LoadModelParams(params_path);
      } catch (const std::invalid_argument&) {
        throw;
      } catch (const std::exception& e) {
        throw std::invalid_argument(std::string("--params: ") + e.what());
      }
    }
    if (!scenario_path.empty()) {
      std::string text;
      if (!ramone::wire::ReadTextFile(scenario_path, &text)) {
        throw std::invalid_argument("--scenario: cannot read " + scenario_path);
      }
      const std::string error = ramone::wire::ParseTextproto(text, &scenario);
      if (!error.empty()) throw std::invalid_argument("--scenario: " + error);
      try {
        model = ramone::control::ModelForScenario(model, scenario);
        disturbance = ramone::control::DisturbanceFromScenario(scenario);
      } catch (const std::exception& e) {
        throw std::invalid_argument(std::string("--scenario: ") + e.what());
      }
    }
    if (!std::isfinite(speed) || speed < 0.05 || speed > 1.5) {
      throw std::invalid_argument("--speed must be within 0.05 ... 1.5 m/s, got " +
                                  std::to_string(speed));
    }
    if (gains_text.empty() && !run) {
      throw std::invalid_argument("--gains is required (hand or k_fc,k_fp,k_hip,k_knee), or --run");
    }
    gains = gains_text.empty() ? run->gains : ParseGains(gains_text);
    // A run's episode section, each option given over it.
    ramone::pb::EpisodeConfig config = run ? run->episode : ramone::pb::EpisodeConfig{};
    if (duration) {
      if (!std::isfinite(*duration) || *duration <= 0.0 || *duration > 600.0) {
        throw std::invalid_argument("--duration must be within (0, 600] s, got " +
                                    std::to_string(*duration));
      }
      config.set_duration_s(*duration);
    }
    if (start == "standing") config.set_start(ramone::pb::START_STANDING);
    if (start == "orbit" && app.count("--start") > 0) config.set_start(ramone::pb::START_ORBIT);
    if (control_period) config.set_control_period_s(*control_period);
    if (start_push) config.set_start_push(*start_push);
    if (start_push_phase) config.set_start_push_phase(*start_push_phase);
    if (start_push_max_speed) config.set_start_push_max_speed(*start_push_max_speed);
    params = ramone::control::ResolveEpisodeParams(config);
    if (run) {
      spdlog::info(
          "{}'s best gains at {:g} m/s: k_fc {:.6g}, k_fp {:.6g}, k_hip {:.6g}, k_knee {:.6g}{}; "
          "{:g} s from {}, start push {:g}, control period {:g} s",
          run_dir, run->speed, gains.k_fc, gains.k_fp, gains.k_hip, gains.k_knee,
          gains_text.empty() ? "" : " (--gains)", params.duration_s,
          params.start == ramone::control::EpisodeStart::kStanding ? "standing" : "the orbit",
          params.start_push, params.control_period_s);
    }
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "ramone-episode: %s\n", e.what());
    return kBadInput;
  }

  try {
    ramone::sim::Simulation sim{model};
    std::unique_ptr<ramone::sim::TraceWriter> trace;
    ramone::control::EpisodeHooks hooks;
    if (!trace_path.empty()) {
      trace = std::make_unique<ramone::sim::TraceWriter>(trace_path);
      hooks.trace = trace.get();
    }
    const ramone::pb::EpisodeResult r =
        ramone::control::RunEpisode(&sim, ramone::control::DefaultGaitLibrary(), gains, speed,
                                    params, disturbance, hooks);
    if (trace) trace->Close();
    std::printf(
        "{\"cost\": %.17g, \"fell\": %s, \"fall_time\": %.17g, \"walking\": %s, \"cot\": %.17g, "
        "\"mean_speed\": %.17g, \"speed_error\": %.17g, \"steps\": %d, \"sim_time\": %.17g, "
        "\"scuffs\": %d, \"wall_time\": %.6f}\n",
        r.cost(), r.fell() ? "true" : "false", r.fall_time(), r.walking() ? "true" : "false",
        r.cot(), r.mean_speed(), r.speed_error(), r.steps(), r.sim_time(), r.scuffs(),
        r.wall_time());
    if (r.fell()) spdlog::info("fell at {:.3f} s: {}", r.fall_time(), r.fall_reason());
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
  return 0;
}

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
  std::string library_path;
  app.add_option("--speed", speed, "desired speed, m/s (0.05 ... 1.5)")->required();
  app.add_option("--gains", gains_text, "hand, library (a co-designed library's own), or k_fc,k_fp,k_hip,k_knee")->required();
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
  app.add_option("--gait-library", library_path,
                 "pb.GaitLibrary textproto to run instead of the built-in library (e.g. a "
                 "co-designed one, docs/codesign.md)");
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
  std::optional<ramone::control::GaitLibrary> library;
  try {
    if (!library_path.empty()) {
      try {
        library.emplace(ramone::control::LoadGaitLibrary(library_path));
      } catch (const std::exception& e) {
        throw std::invalid_argument(std::string("--gait-library: ") + e.what());
      }
      spdlog::info("gait library {} ({})", library_path, library->content_hash());
    }
    if (!params_path.empty()) {
      try {
        model = ramone::sim::LoadModelParams(params_path);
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
    if (gains_text == "library") {
      // The gains a co-designed library's gait at this speed was designed with.
      const ramone::control::Gait& g =
          (library ? *library : ramone::control::DefaultGaitLibrary()).ForSpeed(speed);
      if (g.proto.gains_size() != ramone::control::kGainCount) {
        throw std::invalid_argument("--gains library: the library's gait at " +
                                    std::to_string(g.speed) + " m/s records no gains");
      }
      gains = ParseGains(fmt::format("{},{},{},{}", g.proto.gains(0), g.proto.gains(1),
                                     g.proto.gains(2), g.proto.gains(3)));
    } else {
      gains = ParseGains(gains_text);
    }
    ramone::pb::EpisodeConfig config;
    if (duration) {
      if (!std::isfinite(*duration) || *duration <= 0.0 || *duration > 600.0) {
        throw std::invalid_argument("--duration must be within (0, 600] s, got " +
                                    std::to_string(*duration));
      }
      config.set_duration_s(*duration);
    }
    if (start == "standing") config.set_start(ramone::pb::START_STANDING);
    if (control_period) config.set_control_period_s(*control_period);
    if (start_push) config.set_start_push(*start_push);
    if (start_push_phase) config.set_start_push_phase(*start_push_phase);
    if (start_push_max_speed) config.set_start_push_max_speed(*start_push_max_speed);
    params = ramone::control::ResolveEpisodeParams(config);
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
        ramone::control::RunEpisode(&sim, library ? *library : ramone::control::DefaultGaitLibrary(),
                                    gains, speed, params, disturbance, hooks);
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

#include "control/episode_cli.h"

#include <filesystem>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "control/scenario.h"
#include "proto/field_ranges.h"
#include "proto/textproto.h"

namespace ramone::control {
namespace {

// Runs `f`, prefixing any std::invalid_argument with `flag`.
template <typename F>
auto Named(const std::string& flag, F f) {
  try {
    return f();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(flag + ": " + e.what());
  }
}

}  // namespace

Gains ParseGains(const std::string& text) {
  if (text == "hand") return HandTunedGains();
  std::vector<double> v;
  std::size_t at = 0;
  for (;;) {
    const std::size_t comma = text.find(',', at);
    const std::string item = text.substr(at, comma == std::string::npos ? comma : comma - at);
    std::size_t used = 0;
    double x = 0.0;
    try {
      x = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (item.empty() || used != item.size()) {
      throw std::invalid_argument("--gains: '" + item + "' is not a number (expected hand or " +
                                  "KFC,KFP,KHIP,KKNEE)");
    }
    v.push_back(x);
    if (comma == std::string::npos) break;
    at = comma + 1;
  }
  if (v.size() != static_cast<std::size_t>(kGainCount)) {
    throw std::invalid_argument("--gains: expected hand or KFC,KFP,KHIP,KKNEE (4 numbers), got " +
                                std::to_string(v.size()));
  }
  const Gains g = GainsFromValues(v);
  Named("--gains", [&] {
    ValidateGains(g);
    return 0;
  });
  return g;
}

namespace {

// The library file the episode runs on, and the flag its errors name: --gait-library (its
// kBuiltInLibrary: none), else the run's own file (a co-design run's gaits.textproto, the file a
// job named); none: the built-in.
std::pair<std::string, std::string> LibraryPath(const EpisodeArgs& a,
                                                const std::optional<RunInputs>& run) {
  if (a.library_path == kBuiltInLibrary) return {"", "--gait-library"};
  if (!a.library_path.empty() || !run) return {a.library_path, "--gait-library"};
  if (run->codesign) {
    const std::string path = (std::filesystem::path(a.run_dir) / "gaits.textproto").string();
    if (!std::filesystem::exists(path)) {
      throw std::invalid_argument("--run: a co-design run's gains go with its gait library, and " +
                                  path + " is missing: write it with ramone-gait-library --run " +
                                  a.run_dir + " --out " + path + ", or give --gait-library");
    }
    return {path, "--run"};
  }
  return {run->gait_library_file, "--run"};
}

// Loads the library file (if any) into s->library, and checks a run's recorded library hash
// against the library the episode runs on.
void ResolveLibrary(const EpisodeArgs& a, const GaitLibrary& built_in, EpisodeSetup* s) {
  const auto [library_path, library_flag] = LibraryPath(a, s->run);
  if (!library_path.empty()) {
    s->library.emplace(Named(library_flag, [&] { return LoadGaitLibrary(library_path); }));
    s->library_source = library_path;
  }
  const GaitLibrary& library = s->library ? *s->library : built_in;
  if (s->run && !s->run->codesign && !s->run->gait_library.empty() &&
      s->run->gait_library != library.content_hash()) {
    throw std::invalid_argument("--run: the run used gait library " + s->run->gait_library +
                                ", the episode's library " +
                                (s->library ? s->library_source : std::string("(built in)")) +
                                " is " + library.content_hash());
  }
}

// The run's held-out validation scenario a.validation_scenario at its speed.
pb::Scenario ValidationScenario(const EpisodeArgs& a, const std::optional<RunInputs>& run) {
  if (!run) throw std::invalid_argument("needs --run (the run whose validation it draws)");
  if (!a.scenario_path.empty()) throw std::invalid_argument("excludes --scenario");
  if (!run->robustness) {
    throw std::invalid_argument(a.run_dir + " is not a robust job's run: it has no validation set");
  }
  const pb::RobustnessConfig rc = ResolveRobustness(*run->robustness);
  const int n = *a.validation_scenario;
  if (n < 0 || n >= rc.validation_scenarios()) {
    throw std::invalid_argument(std::to_string(n) + " is not one of the run's " +
                                std::to_string(rc.validation_scenarios()) +
                                " validation scenarios (0 ... " +
                                std::to_string(rc.validation_scenarios() - 1) + ")");
  }
  return DrawScenario(rc, a.validation_seed.value_or(run->seed), run->speed, 0, n,
                      ScenarioStream::kValidation);
}

// The model (the run's, --params over it) and the disturbance of --scenario or of the run's
// validation scenario into *s.
void ResolveModel(const EpisodeArgs& a, EpisodeSetup* s) {
  if (s->run) {
    s->model = Named("--run: its model", [&] { return sim::FromProto(s->run->model); });
  }
  if (!a.params_path.empty()) {
    s->model = Named("--params", [&] {
      if (!s->run) return sim::LoadModelParams(a.params_path);
      // The file's fields over the run's model.
      pb::ModelParams merged = s->run->model;
      merged.MergeFrom(sim::ReadModelParamsFile(a.params_path));
      return sim::FromProto(merged);
    });
  }
  if (!a.scenario_path.empty()) {
    s->scenario = Named("--scenario", [&] {
      pb::Scenario scenario;
      const std::string error =
          wire::ParseTextproto(wire::ReadInputFile(a.scenario_path), &scenario);
      if (!error.empty()) throw std::invalid_argument(a.scenario_path + ": " + error);
      return scenario;
    });
  }
  if (a.validation_scenario) {
    s->scenario = Named("--validation-scenario", [&] { return ValidationScenario(a, s->run); });
  }
  if (s->scenario) {
    Named(a.validation_scenario ? "--validation-scenario" : "--scenario", [&] {
      s->model = ModelForScenario(s->model, *s->scenario);
      s->disturbance = DisturbanceFromScenario(*s->scenario);
      return 0;
    });
  }
}

// The gains: --gains (hand, numbers, or the library's gait's), else the run's best.
Gains ResolveGains(const EpisodeArgs& a, const GaitLibrary& library,
                   const std::optional<RunInputs>& run) {
  if (a.gains.empty() && !run) {
    throw std::invalid_argument("--gains is required (hand or k_fc,k_fp,k_hip,k_knee), or --run");
  }
  if (a.gains != "library") return a.gains.empty() ? run->gains : ParseGains(a.gains);
  // The gains a co-designed library's gait at this speed was designed with.
  const Gait& g = library.ForSpeed(a.speed);
  if (g.proto.gains_size() != kGainCount) {
    throw std::invalid_argument("--gains library: the library's gait at " +
                                std::to_string(g.speed) + " m/s records no gains");
  }
  const Gains gains = GainsFromValues(std::span<const double>(g.proto.gains().data(), kGainCount));
  Named("--gains library", [&] {
    ValidateGains(gains);
    return 0;
  });
  return gains;
}

// A run's episode section, each flag given over it.
pb::EpisodeConfig EpisodeFromArgs(const EpisodeArgs& a, const std::optional<RunInputs>& run) {
  pb::EpisodeConfig config = run ? run->episode : pb::EpisodeConfig{};
  if (a.duration) config.set_duration_s(*a.duration);
  if (a.start == "standing") config.set_start(pb::START_STANDING);
  if (a.start == "orbit") config.set_start(pb::START_ORBIT);
  if (a.control_period) config.set_control_period_s(*a.control_period);
  if (a.start_push) config.set_start_push(*a.start_push);
  if (a.start_push_phase) config.set_start_push_phase(*a.start_push_phase);
  if (a.start_push_max_speed) config.set_start_push_max_speed(*a.start_push_max_speed);
  if (a.start_lean) config.set_start_lean(*a.start_lean);
  if (a.step_recovery) config.set_step_recovery(*a.step_recovery);
  if (a.foot_placement == "last-step") config.set_foot_placement(pb::FOOT_PLACEMENT_LAST_STEP);
  if (a.foot_placement == "this-step") config.set_foot_placement(pb::FOOT_PLACEMENT_THIS_STEP);
  if (a.foot_placement_max_speed) {
    config.set_foot_placement_max_speed(*a.foot_placement_max_speed);
  }
  if (a.restart_max_speed) config.set_restart_max_speed(*a.restart_max_speed);
  return config;
}

}  // namespace

EpisodeSetup ResolveEpisodeArgs(const EpisodeArgs& a, const GaitLibrary& built_in) {
  EpisodeSetup s;
  Named("--speed", [&] {
    wire::CheckValue("ramone.pb.Task.speed", a.speed, "speed");
    return 0;
  });
  if (!a.run_dir.empty()) {
    s.run = LoadRunInputs(a.run_dir, a.speed);
  }
  ResolveLibrary(a, built_in, &s);
  ResolveModel(a, &s);
  s.speed = a.speed;
  s.gains = ResolveGains(a, s.library ? *s.library : built_in, s.run);
  s.params = ResolveEpisodeParams(EpisodeFromArgs(a, s.run));
  wire::CheckControlPeriod(s.params.control_period_s, s.model.time_step,
                           "--control-period: episode.control_period_s");
  return s;
}

}  // namespace ramone::control

#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "control/disturbance.h"
#include "control/episode_params.h"
#include "control/gains.h"
#include "control/gait_library.h"
#include "control/run_directory.h"
#include "sim/model_params.h"

namespace ramone::control {

// --gait-library's word for the built-in library (e.g. a co-design run's episode settings with
// the hand-tuned gains on the library they were tuned on).
inline constexpr const char* kBuiltInLibrary = "built-in";

// ramone-episode's command line as CLI11 read it: the flags' values, unchecked.
struct EpisodeArgs {
  double speed = 0.0;
  std::string gains;    // "hand" or "k_fc,k_fp,k_hip,k_knee"; empty: --run's
  std::string run_dir;  // a finished run's directory (control/run_directory.h); empty: none
  std::optional<double> duration;
  std::string start;  // "orbit" or "standing"; empty: the run's start, else the orbit
  std::optional<double> control_period;
  std::string params_path;    // pb.ModelParams textproto
  std::string scenario_path;  // pb.Scenario textproto
  std::string library_path;   // pb.GaitLibrary textproto (--gait-library); empty: see below
  // With --run: the index of its held-out validation scenario to run; none: not one.
  std::optional<int> validation_scenario;
  // With validation_scenario: draw it for this job seed instead of the run's, a scenario of the
  // same distributions that no stage of the run saw (a development set that leaves the
  // held-out set for the final check).
  std::optional<std::uint64_t> validation_seed;
  std::optional<double> start_push, start_push_phase, start_push_max_speed, start_lean,
      step_recovery;
  std::string foot_placement;  // "last-step" or "this-step"; empty: the run's, else last-step
  std::optional<double> foot_placement_max_speed, restart_max_speed;
};

// What the episode runs.
struct EpisodeSetup {
  double speed = 0.0;
  Gains gains;
  EpisodeParams params;
  sim::ModelParams model;
  Disturbance disturbance;
  std::optional<RunInputs> run;          // what --run read (its gains, episode section and model)
  std::optional<pb::Scenario> scenario;  // the scenario the episode runs under (--scenario, or
                                         // the run's validation scenario); none: nominal
  std::optional<GaitLibrary> library;    // the library loaded from a file; none: the built-in one
  std::string library_source;            // where `library` came from (for the log)
};

// Checks the whole command line and resolves it, touching nothing on disk: the files read with
// wire::ReadInputFile (a regular file of bounded size; an empty --params is refused), every
// number against its row of the one range table (proto/field_ranges.h: --speed against the
// task's speed, --duration and the rest against pb.EpisodeConfig's rows, the model's fields),
// the gains against their limits (control/gains.h), and the control period a whole number of
// the model's time step (the scenario's when it sets one). With --run the run's best gains at
// --speed, its episode section, model and gait library are the base (LoadRunInputs) and every
// other flag given overrides its part: --gains the gains, --params fields over the run's model,
// the episode flags over its episode section. The library the episode runs on: --gait-library's
// file (kBuiltInLibrary: `built_in`, whatever the run's), else with --run the run's own (a
// co-design run's DIR/gaits.textproto, the file a job named), else `built_in`; a run's recorded
// library hash must be that library's (a co-design run's gains go with the library written from it
// and are not checked against the hash).
// "--gains library" takes the gains that library's gait at --speed records.
// --validation-scenario N (with --run of a robust job, not with --scenario) runs the run's
// held-out validation scenario N at --speed, drawn again from its seed and robustness section as
// its validation drew it (DrawScenario, generation 0 of the validation stream), in the run's
// episode: the episode the run's validation ran for its best gains. Throws
// std::invalid_argument naming the flag and the field
// ("--params: main_body_mass = -1 is outside (0, 100] kg").
EpisodeSetup ResolveEpisodeArgs(const EpisodeArgs& args, const GaitLibrary& built_in);

// "hand" or exactly four comma-separated numbers (no empty item, no trailing comma), each
// within its gain's limits. Throws std::invalid_argument naming --gains.
Gains ParseGains(const std::string& text);

}  // namespace ramone::control

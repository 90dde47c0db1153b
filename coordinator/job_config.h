#pragma once

#include <google/protobuf/descriptor.h>
#include <google/protobuf/message.h>

#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "coordinator/cmaes.h"
#include "coordinator/search_space.h"
#include "coordinator/stop_criteria.h"
#include "proto/episode.pb.h"
#include "proto/field_ranges.h"
#include "proto/gait.pb.h"
#include "proto/job.pb.h"
#include "proto/model.pb.h"

namespace ramone::coordinator {

// A job config that cannot run; what() names the field ("speeds[2]", "stop.tol_x", ...).
class ConfigError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// What the episode objective brings that the coordinator does not own.
struct JobDefaults {
  std::vector<double> episode_initial;  // the hand-tuned gains k_fc, k_fp, k_hip, k_knee
  pb::EpisodeConfig episode;            // the episode's resolved defaults
  pb::ModelParams model;                // the model's defaults, every field set (sim::ToProto)
  // Checks a resolved model; throws std::invalid_argument naming the field. Optional.
  std::function<void(const pb::ModelParams&)> check_model;
  // The content hash of the built-in gait library (control::GaitLibraryHash); empty: none.
  std::string gait_library;
  // The built-in library's design at exactly this speed, if it has a gait there (gait design's
  // start_from_library). Optional.
  std::function<std::optional<pb::GaitDesign>(double speed)> library_design;
  // Loads a gait library file (JobConfig.gait_library_file) and returns its content hash; throws
  // naming what is wrong. Optional (without it a config naming a file is refused).
  std::function<std::string(const std::string& path)> library_hash;
};

// Default box of the four gains for the episode objective (natural units: rad, rad per m/s,
// N m/rad, N m/rad).
inline const std::vector<double> kDefaultGainLower = {0.005, 0.005, 5.0, 5.0};
inline const std::vector<double> kDefaultGainUpper = {1.0, 2.0, 2000.0, 2000.0};
// Default box of a co-design job's design scales (control/codesign.h).
inline constexpr double kDefaultScaleLower = 0.5;
inline constexpr double kDefaultScaleUpper = 2.0;

// Range validation: every numeric field of a JobConfig has its range in the one table of
// proto/field_ranges.h (wire::CheckRanges); CheckRanges here is it with a RangeError thrown as
// ConfigError. Only the cross-field rules (lower < upper, mu <= lambda, the control period a
// whole number of every time step, ...) are written in ResolveJobConfig.
void CheckRanges(const google::protobuf::Message& message, const std::string& path = "");

// Parses a JobConfig textproto; throws ConfigError with `what`, line and column on a syntax error
// or an unknown field. LoadJobConfig reads a file first: ConfigError when it is unreadable, a
// directory or empty (an empty config would silently run the default 10-speed sweep).
pb::JobConfig ParseJobConfig(const std::string& text, const std::string& what);
pb::JobConfig LoadJobConfig(const std::string& path);

// Gait design jobs (OBJECTIVE_GAIT_DESIGN): the search is the unit box of control::DesignBoxFor,
// linear, BOUND_PENALTY with penalty 100, sigma0 0.15, starting from control::DefaultDesign; the
// model is resolved as for episodes; gait_design's scoring takes its defaults (the hand-tuned
// gains) and every override's is checked merged; start_from_library becomes per-speed
// speed_overrides[].start (the library's design, clamped into the box).
// Fills every default (seed 1, the paper's speed order 0.4 0.3 0.2 0.1 0.5 ... 1.0, the gain box,
// sigma0 0.3, lambda and mu from n, the stop criteria's defaults, episode defaults, for the
// episode objective the model: defaults.model with every field of config.model over it; a set
// restart section through ResolveRestart, its last restart's lambda at most 10000) and checks
// everything a run would otherwise trip on: CheckRanges first (before anything is sized from a
// field), then the cross-field rules, then CheckRanges again on the result. The result is what the
// run uses and what it writes as config.textproto. Throws ConfigError naming the field.
pb::JobConfig ResolveJobConfig(const pb::JobConfig& config, const JobDefaults& defaults);

// Refuses (ConfigError naming gait_library) a resolved episode config whose gait library is not
// `built_in`, the hash of this build's library: a resumed run must go on with the library it
// started with. A config from before the hash was recorded passes (nothing to compare), and so
// does one with a gait_library_file (the Sweep checks the file's hash when it loads it).
void CheckGaitLibrary(const pb::JobConfig& resolved, const std::string& built_in);

// The settings of stage k (speeds[k]) of a resolved config, overrides merged.
struct StageSettings {
  double speed = 0;
  CmaesParams params;
  double sigma0 = 0;
  StopSettings stop;
  std::uint64_t seed = 0;            // this stage's CMA-ES seed, derived from the job seed and k
  std::vector<double> start;         // speed_overrides[].start; empty: the nearest speed's best
  pb::GaitDesignConfig gait_design;  // gait design jobs: the job's scoring, the override's merged
};
StageSettings StageFor(const pb::JobConfig& resolved, int k);
// A gait design job's scoring at `speed`: the job's with that speed's override merged over it
// (StageSettings::gait_design, without the rest of StageFor's work; each task carries it).
pb::GaitDesignConfig StageGaitDesign(const pb::JobConfig& resolved, double speed);

// Text form of a config (for config.textproto).
std::string ToTextproto(const pb::JobConfig& config);

}  // namespace ramone::coordinator

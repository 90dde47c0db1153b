#pragma once

#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "coordinator/cmaes.h"
#include "coordinator/search_space.h"
#include "coordinator/stop_criteria.h"
#include "proto/ramone.pb.h"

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
};

// Default box of the four gains for the episode objective (natural units: rad, rad per m/s,
// N m/rad, N m/rad).
inline const std::vector<double> kDefaultGainLower = {0.005, 0.005, 5.0, 5.0};
inline const std::vector<double> kDefaultGainUpper = {1.0, 2.0, 2000.0, 2000.0};

// Parses a JobConfig textproto; throws ConfigError with `what`, line and column on a syntax error
// or an unknown field. LoadJobConfig reads a file first (ConfigError when unreadable).
pb::JobConfig ParseJobConfig(const std::string& text, const std::string& what);
pb::JobConfig LoadJobConfig(const std::string& path);

// Fills every default (seed 1, the paper's speed order 0.4 0.3 0.2 0.1 0.5 ... 1.0, the gain box,
// sigma0 0.3, lambda and mu from n, the stop criteria's defaults, episode defaults, for the
// episode objective the model: defaults.model with every field of config.model over it) and checks
// everything a run would otherwise trip on. The result is what the run uses and what it writes
// as config.textproto. Throws ConfigError naming the field.
pb::JobConfig ResolveJobConfig(const pb::JobConfig& config, const JobDefaults& defaults);

// The settings of stage k (speeds[k]) of a resolved config, overrides merged.
struct StageSettings {
  double speed = 0;
  CmaesParams params;
  double sigma0 = 0;
  StopSettings stop;
  std::uint64_t seed = 0;  // this stage's CMA-ES seed, derived from the job seed and k
};
StageSettings StageFor(const pb::JobConfig& resolved, int k);

// Text form of a config (for config.textproto).
std::string ToTextproto(const pb::JobConfig& config);

}  // namespace ramone::coordinator

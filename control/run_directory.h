#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "control/gains.h"
#include "proto/episode.pb.h"
#include "proto/model.pb.h"
#include "proto/scenario.pb.h"

namespace ramone::control {

// What a finished run's best gains at one speed were evaluated with, read back from its run
// directory (docs/optimiser.md, "The run directory"), so that one episode reproduces them:
//   config.textproto  the resolved pb::JobConfig: its episode section (duration, start, control
//                     period, the start push, fall limits), model and gait library hash
//   results.json      pb::ResultsFile: the best gains of each finished speed
// A run of a robust job gives its nominal episode (the robust scenarios are not applied), and
// its seed and robustness section, from which one of its held-out validation scenarios can be
// drawn again (ramone-episode --validation-scenario).
struct RunInputs {
  pb::EpisodeConfig episode;      // the run's resolved episode section
  pb::ModelParams model;          // the run's resolved model (every field set)
  std::string gait_library;       // the run's gait library hash (empty: a run from before it)
  std::string gait_library_file;  // the library file the job named (JobConfig.gait_library_file)
  bool codesign = false;          // a co-design run: its gains go with DIR/gaits.textproto
  std::uint64_t seed = 0;         // the job's seed
  Gains gains;                    // the best gains at the speed asked for
  double speed = 0.0;             // that speed, as the run lists it
  std::vector<double> speeds;     // every finished speed of the run, ascending
  // A robust job's resolved robustness section; none: not a robust job.
  std::optional<pb::RobustnessConfig> robustness;
};

// Reads `dir`'s config.textproto and results.json and picks the finished speed equal to `speed`
// (within 1e-9 m/s). Throws std::invalid_argument naming the file and what is wrong: a missing
// or unparsable file, a run that is not of the episode objective, no finished speed there (the
// message lists the run's speeds), gains missing or out of range.
RunInputs LoadRunInputs(const std::filesystem::path& dir, double speed);

}  // namespace ramone::control

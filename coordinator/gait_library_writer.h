#pragma once

#include <string>

#include "control/gait_library.h"
#include "proto/checkpoint.pb.h"
#include "proto/gait.pb.h"

namespace ramone::coordinator {

// The gait library a finished gait design run (OBJECTIVE_GAIT_DESIGN) stands for. For each
// finished speed of `run`: its best design (control::DesignFromUnit of best_x) built by
// control::DesignGait on the run's model, scored again (control::ScoreGait with the run's
// episode and the stage's scoring; deterministic, so it is the score the worker reported), and
// given the periodic initial state of its own walking (the state at the touchdown that begins
// step 5) when that scores at least as well; design_cost, design_cot and design_mean_speed are
// the chosen gait's episode's. Gaits of `keep` (may be null) at speeds the run did not finish
// are kept. Gaits are sorted by speed; generated_by says which job made them. `built_in` is the
// library the run's workers had (the standing episode of gait_design.from_standing uses it).
// A co-design run (episode objective with codesign) gives the run's own library (its
// gait_library_file, else `built_in`) with each finished speed's gait replaced by
// control::CodesignGait of its best point on the run's model (the gait its nominal episodes ran),
// the best gains recorded in the gait's `gains`; with `keep`, keep's gaits stand at the speeds the
// run did not finish (a second pass over some speeds on top of a first pass's library).
// Throws std::invalid_argument when the run is not a gait design or co-design run, has no finished
// speed, names another library than built_in, or a best design cannot be built.
pb::GaitLibrary LibraryFromRun(const pb::SweepCheckpoint& run, const pb::GaitLibrary* keep,
                               const control::GaitLibrary& built_in);

// The library as the file control/gaits/gaits.textproto holds it: a comment line, then text.
std::string GaitLibraryText(const pb::GaitLibrary& library);

}  // namespace ramone::coordinator

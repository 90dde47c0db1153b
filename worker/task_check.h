#pragma once

#include "control/episode_params.h"
#include "control/gains.h"
#include "proto/task.pb.h"

namespace ramone::worker {

// The kinds of task a backend runs beyond an OBJECTIVE_EPISODE task without co-design.
struct TaskKinds {
  bool gait_design = false;  // OBJECTIVE_GAIT_DESIGN (x: a design in control::DesignBoxFor's box)
  bool codesign = false;     // task.codesign on an episode task (x: gains, then design scales)
};

// What CheckTask read from a task it accepted.
struct CheckedTask {
  control::EpisodeParams episode;  // task.episode, resolved
  control::Gains gains;            // x's first control::kGainCount values (zero: a gait design)
  control::Gains design_gains;     // task.design_gains, else `gains`: a co-design's orbit gains
};

// The one check of a task's shape and numbers that every backend makes before it runs
// anything, in this order:
//   1. task.objective is OBJECTIVE_EPISODE, or OBJECTIVE_GAIT_DESIGN when kinds.gait_design;
//   2. every number against the one range table and the cross-field rules (wire::CheckTask);
//   3. task.codesign only when kinds.codesign, and never on a gait design task;
//   4. task.x: an episode task's four gains (control::kGainCount), each within
//      control::ValidateGains' range, followed with task.codesign by one scale per named design
//      parameter (control::CodesignFields); a gait design task's control::kDesignDim values;
//      task.design_gains only with task.codesign, four gains within the same range;
//   5. the episode settings resolved by the coordinator (control::FromTaskProto: every field
//      set, the worker fills in no default).
// A backend's own rules (the sim's model and gait library, the robot's trial limits, start and
// sim-gate) come on top. Throws std::invalid_argument naming the field ("task.x must hold the
// four gains", "gain k_fc = ...", wire::RangeError "task.speed = 5 ...").
CheckedTask CheckTask(const pb::Task& task, const TaskKinds& kinds);

}  // namespace ramone::worker

#pragma once

#include <cstddef>
#include <vector>

#include "proto/checkpoint.pb.h"
#include "proto/scenario.pb.h"

namespace ramone::coordinator {

// The final selection of a robust stage (RobustnessConfig.selection_scenarios,
// docs/robustness.md): what a stage records of its best points and how the pick among them is
// made. Pure functions on the stage's StageResult; the sweep (coordinator/sweep.cc) evaluates
// the points.
//
// Why: a robust stage's incumbent best meets every generation's fresh training set and any
// candidate that beats it on that set replaces it, so the stage's best is the winner of its
// latest set of M scenarios. The selection runs the stage's last few best points on one larger
// set of their own (the same scenarios for every point: common random numbers) and keeps the
// best of them there.

// Whether the job's final selection is on (selection_scenarios > 0).
bool SelectionOn(const pb::RobustnessConfig& resolved);

// Records the stage's current best (best_x, best_generation, best, best_training,
// best_scenario_set) in stage->best_points, oldest first: when it is the last recorded point
// (the same x) that record takes its best, training summary and scenario set (the incumbent
// measured on a later set); otherwise an earlier record of the same x is dropped and the best
// is appended (or replaces the last record when that one became best in the same generation:
// one record per generation), and the oldest records beyond `keep` are dropped. Throws
// std::invalid_argument for keep < 1.
void RecordBestPoint(int keep, pb::StageResult* stage);

// The pick among the points' summaries on the selection scenarios (in best_points' order): the
// higher walking fraction, then the lower mean cost (control::BetterSummary); ties go to the
// later point. Throws std::invalid_argument for no summaries.
std::size_t PickSelection(const std::vector<pb::ScenarioSummary>& summaries);

// Stores each point's selection summary in stage->best_points and the pick in stage->selection
// (`scenarios`: the selection scenarios drawn), and makes the picked point the stage's best: its
// x, generation, aggregate, training summary and scenario set. Throws std::invalid_argument
// unless there is one summary per recorded point and at least one.
void TakeSelection(const std::vector<pb::ScenarioSummary>& summaries, int scenarios,
                   pb::StageResult* stage);

}  // namespace ramone::coordinator

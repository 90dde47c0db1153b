#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "coordinator/job_config.h"
#include "coordinator/stop_criteria.h"
#include "proto/checkpoint.pb.h"
#include "proto/job.pb.h"

namespace ramone::coordinator {

// The restart rule of a stage's search (JobConfig.restart, pb::RestartConfig): what decides a
// restart and the settings of every search of a stage. Pure functions; the sweep
// (coordinator/sweep.cc) evaluates the restart points and builds the new CMA-ES.
//
// RESTART_IPOP (after IPOP-CMA-ES, Auger and Hansen, CEC 2005): a stage's search that has not
// walked (no evaluation of it, its start point included, has the verdict walking) is restarted
//   - when it has run `generations` generations, or
//   - with on_stop, when a local criterion (tol_fun, tol_x, stagnation, max_condition) stops it,
// while fewer than max_restarts restarts were made and the stage's budget (stop.max_evaluations,
// stop.max_generations: they count every search of the stage) still holds one generation of the
// next search. Restart r (1, 2, ...) samples lambda_r = floor(lambda_0 f^r) candidates with
// mu_r = max(1, floor(mu_0 f^r)) parents (f = population_factor), sigma0 the stage's, its seed
// the first xoshiro output of the stage's seed + golden ratio * r. Why: on a plateau of falls
// (every candidate falls at once: the same cost), CMA-ES has no ranking to follow and stops by
// tol_fun while its sigma shrinks; a larger population sees further and a start from gains that
// walk nearby gives it a slope. The start point is chosen by the sweep (Sweep::Restart).

// Fills the defaults of a job's restart section (rule RESTART_NONE when unset; generations 5,
// population_factor 2, max_restarts 3, on_stop true) and checks the rule is known. Throws
// ConfigError naming the field.
pb::RestartConfig ResolveRestart(const pb::RestartConfig& config);

// The CMA-ES settings of search `restarts` (0: the stage's first) of a stage: lambda and mu
// scaled as above, the seed derived; the rest as StageFor.
StageSettings SearchSettings(const StageSettings& stage, const pb::RestartConfig& rule,
                             int restarts);

// StageFor(resolved, k) for the running search of stage k, whose StageResult is `current`
// (current.restarts_size() restarts so far): SearchSettings, with the stop budgets less what the
// earlier searches of the stage used (so that CheckStop on the running CMA-ES applies the
// stage's budget).
StageSettings RunningSearch(const pb::JobConfig& resolved, int k, const pb::StageResult& current);

// After a told generation of the running search (`search_generations` generations told, `stop`
// what CheckStop said): the reason for a restart, or nothing.
std::optional<std::string> RestartReason(const pb::JobConfig& resolved, int k,
                                         const pb::StageResult& current,
                                         std::int64_t search_generations,
                                         const std::optional<StopReason>& stop);

// The stage's generations and candidate evaluations before its running search.
std::int64_t GenerationsBefore(const pb::StageResult& current);
std::int64_t EvaluationsBefore(const pb::StageResult& current);

}  // namespace ramone::coordinator

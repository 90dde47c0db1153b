#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "coordinator/evaluator.h"
#include "proto/ramone.pb.h"

namespace ramone::coordinator {

// The paper's speed sweep ("Initialization of CMA"): one CMA-ES run per speed in the order of
// config.speeds, stage k started from the best evaluated point of the finished stage whose speed
// is nearest speeds[k] (ties: the one finished first), stage 0 from search.initial. With
// evaluate_initial, search.initial (the hand-tuned gains) is also evaluated once at every speed.
// Each stage's start point is evaluated at the stage's speed (once: it is search.initial at stage
// 0) and is the stage's first best, so a stage's best is never worse than its start.
//
// Every CMA-ES candidate is evaluated at its projection onto the search box (SearchSpace) through
// the Evaluator; CMA-ES is told cost + bound penalty (+inf for a result with an error). A stage's
// best is the evaluated point of lowest cost among those whose episode verdict is `walking`
// (the lowest cost overall while none walks; analytic results never walk), with its full Result.
// CMA-ES itself sees only the costs.
//
// Files in `out_dir`:
//   evaluations.csv  one row per evaluation, appended as results arrive
//   checkpoint.pb    SweepCheckpoint after every generation (written to a temporary, renamed)
//   results.json     best per speed, written after every stage and at the end
// A run from a checkpoint truncates evaluations.csv to the checkpoint's length and continues, so
// a resumed run's files equal an uninterrupted run's. Throws std::runtime_error on I/O errors.
class Sweep {
 public:
  // Starts a new run of a resolved config (ResolveJobConfig).
  Sweep(const pb::JobConfig& resolved, std::filesystem::path out_dir, Evaluator* evaluator);
  // Continues from a checkpoint.
  Sweep(const pb::SweepCheckpoint& checkpoint, std::filesystem::path out_dir, Evaluator* evaluator);

  // Runs the remaining stages; returns the final checkpoint (all stages done).
  pb::SweepCheckpoint Run();

  // Reads out_dir/checkpoint.pb; throws std::runtime_error when missing or unreadable.
  static pb::SweepCheckpoint LoadCheckpoint(const std::filesystem::path& dir);

 private:
  void StartStage();
  void StartNominalStage(const std::vector<std::vector<double>>& points,
                         const std::vector<const char*>& kinds);
  void StartRobustStage(const std::vector<std::vector<double>>& points,
                        const std::vector<const char*>& kinds);
  bool RunGeneration();  // true when the stage stopped
  // Robust evaluation: the stage's best and the hand-tuned gains on the held-out scenarios and
  // in the nominal episodes (StageResult.validation).
  void Validate();
  // The training scenarios of a generation of the running stage.
  std::vector<pb::Scenario> TrainingScenarios(std::int64_t generation) const;
  // The aggregate of results[first .. first + count): cost = the mean cost, the first error.
  pb::Result Aggregate(const std::vector<pb::Result>& results, std::size_t first,
                       std::size_t count, pb::ScenarioSummary* summary) const;
  void WriteCheckpoint();
  void WriteResults() const;
  // A task at the running stage's speed; with a scenario (robust evaluation), and with the
  // episode's duration replaced when duration_s > 0.
  pb::Task MakeTask(const std::vector<double>& x, const pb::Scenario* scenario = nullptr,
                    double duration_s = 0);

  pb::SweepCheckpoint state_;
  std::filesystem::path out_dir_;
  Evaluator* evaluator_;
};

// results.json for a checkpoint's finished stages (the keys in README).
std::string ResultsJson(const pb::SweepCheckpoint& state);

}  // namespace ramone::coordinator

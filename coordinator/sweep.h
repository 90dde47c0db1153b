#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "coordinator/checkpoint_store.h"
#include "coordinator/evaluator.h"
#include "coordinator/results_writer.h"
#include "proto/checkpoint.pb.h"
#include "proto/episode.pb.h"
#include "proto/gait.pb.h"
#include "proto/job.pb.h"
#include "proto/scenario.pb.h"
#include "proto/task.pb.h"

namespace ramone::coordinator {

class Cmaes;           // coordinator/cmaes.h
struct StageSettings;  // coordinator/job_config.h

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
// With JobConfig.restart (coordinator/restart_rule.h) a stage's search that has not walked is
// restarted with a larger population (Restart); the stage's generations, scenario sets, best
// and budget run on across its searches, and StageResult.restarts records each restart.
//
// With robustness.selection_scenarios (coordinator/final_selection.h) a robust stage records its
// last selection_points distinct best points (StageResult.best_points) and, after its search
// stops and before its validation, runs them all on the same scenarios of the selection stream;
// the pick becomes the stage's best (what the validation, results.json, the gait library and
// the next stage's start use). A checkpoint follows the selection, so a resumed run validates
// the same pick; a run stopped during the selection runs it again, identically.
//
// Files in `out_dir`:
//   evaluations.csv  one row per evaluation, appended as results arrive
//   config.textproto the resolved config, written when a new run starts
//   checkpoint.pb    SweepCheckpoint after a generation when the last one is a second old
//                    (SetCheckpointPeriod), and at every stage's end; led by its length and
//                    checksum
//   results.json     best per speed, written after every stage and at the end; with
//                    robot_validation also "robot": the sim-gate and the robot's trials per speed
// Every file but the appended CSV is replaced whole (WriteFileDurably: fsync of the file and its
// directory); the CSV is fsynced before each checkpoint that counts its rows. A run from a
// checkpoint truncates evaluations.csv to the checkpoint's length and continues, so a resumed
// run's files equal an uninterrupted run's. Throws std::runtime_error on I/O errors.
//
// A stage in which no evaluation succeeded (every one came back with an error) ends the run
// after its first generation with std::runtime_error, leaving results.json without it, so a job
// whose evaluations all fail never looks finished.
//
// Progress: after every generation one line with the stage (k/n), the speed, the generation's
// and the stage's best, the run's evaluations against its budget (every stage run to its
// max_evaluations, rounded up to whole generations) and the time that budget would still take at
// this process's rate (an upper bound: stages often stop earlier).
//
// The robot stage (config.robot_validation): after the last speed, for each finished speed in
// run order, the sim-gate batch (standing start, 1 ms period: a nominal episode and the gate's
// scenario episodes, kind "gate" in evaluations.csv), then, when the gate passes, a batch of
// `trials` robot tasks carrying the gate record (kind "robot"); each speed's RobotStageResult is
// checkpointed (SweepCheckpoint.robot), so a resumed run continues with the next speed.
//
// Stopping: with a stop flag set (SetStopFlag), Run() returns control by throwing Interrupted at
// the next point where the checkpoint is complete (after a generation's checkpoint; the batch in
// flight is finished first unless the evaluator itself is stopped).
class Interrupted : public std::runtime_error {
 public:
  explicit Interrupted(int signal)
      : std::runtime_error("interrupted by signal " + std::to_string(signal)), signal_(signal) {}
  int signal() const { return signal_; }

 private:
  int signal_;
};

class Sweep {
 public:
  // Starts a new run of a resolved config (ResolveJobConfig).
  Sweep(const pb::JobConfig& resolved, std::filesystem::path out_dir, Evaluator* evaluator);
  // Continues from a checkpoint.
  Sweep(const pb::SweepCheckpoint& checkpoint, std::filesystem::path out_dir, Evaluator* evaluator);

  // Runs the remaining stages; returns the final checkpoint (all stages done).
  pb::SweepCheckpoint Run();

  // A non-zero value (the signal number) makes Run() throw Interrupted at its next checkpoint.
  void SetStopFlag(const std::atomic<int>* flag) { stop_ = flag; }
  // Checkpoints within a stage at most this often (default 1 s; 0: after every generation).
  void SetCheckpointPeriod(std::chrono::milliseconds period) { checkpoint_period_ = period; }
  // Evaluations of CMA-ES candidates so far (all stages) and the run's budget of them.
  std::int64_t evaluations() const;
  std::int64_t budget() const;
  int stages_done() const { return state_.done_size(); }

  // Reads and checks dir/checkpoint.pb without changing anything: its length and checksum, its
  // config against dir/config.textproto (and resolving to itself), stage and generation in
  // range, its CMA-ES state belonging to the stage, csv_bytes at least the header and ending a
  // row of evaluations.csv, the rows up to it carrying task ids 1, 2, ... and next_task_id the
  // next one. Throws ConfigError saying what is wrong (the coordinator exits 2).
  static pb::SweepCheckpoint LoadCheckpoint(const std::filesystem::path& dir);

 private:
  void StartStage();
  bool RunGeneration();  // true when the stage stopped
  struct Generation;
  struct GenerationTally;
  // Tells the search a generation's costs in candidate order (robust: each candidate's aggregate
  // over the scenario set, + robustness.not_walking_penalty; nominal: an error or NaN is
  // +infinity), with the bound penalty; a candidate that beats the stage's best becomes its
  // best; tallies rows, falls and errors.
  void TellRobust(const Generation& g, GenerationTally* tally);
  void TellNominal(const Generation& g, GenerationTally* tally);
  // The generation's log line (and a warning when evaluations came back with an error).
  void LogGeneration(const GenerationTally& tally, const Cmaes& es, double speed,
                     std::int64_t generation, std::size_t episodes,
                     double episodes_per_second) const;
  // After a generation told: restarts the search when the restart rule says so (false), or
  // records and logs the stage's stop (true); false when the search goes on.
  bool StopOrRestart(const StageSettings& s, const Cmaes& es);
  void WriteCheckpoint(bool now);  // now = false: only after checkpoint_period_
  void WriteResults() const;
  void CheckStopFlag();  // writes the checkpoint and throws Interrupted when asked to stop
  std::string ProgressLine() const;
  void StartNominalStage(const std::vector<std::vector<double>>& points,
                         const std::vector<const char*>& kinds);
  void StartRobustStage(const std::vector<std::vector<double>>& points,
                        const std::vector<const char*>& kinds);
  // JobConfig.restart (coordinator/restart_rule.h): a new search of the running stage, with the
  // next restart's population, from the better of search.initial and the nearest walking
  // speed's best, both evaluated at this speed (kind "restart" in evaluations.csv, index 0 and
  // 1, the stage's generation; under robust evaluation on the new search's first scenario set,
  // with the incumbent); recorded in StageResult.restarts and logged.
  void Restart(const std::string& reason);
  // A restart's candidate starts and where each comes from: search.initial, and the best of the
  // nearest finished speed that walks there (ties: the one finished first) unless it is
  // search.initial.
  struct RestartStarts {
    std::vector<std::vector<double>> points;
    std::vector<std::string> origins;
  };
  RestartStarts StartsOfRestart(double speed) const;
  // A restart's evaluated starts: each one's result (robust: the aggregate over the scenario
  // set; an error or a NaN cost is +infinity), its summary (robust) and walking episodes.
  struct PointOutcomes {
    std::vector<pb::Result> outcome;
    std::vector<pb::ScenarioSummary> summaries;
    std::vector<int> walking;
  };
  // The outcomes of n points of m tasks each from the start of results.
  PointOutcomes Outcomes(const std::vector<pb::Result>& results, std::size_t n,
                         std::size_t m) const;
  // Picks the restart's start from its evaluated points (the neighbour's best unless
  // search.initial is strictly better) and makes any point that beats the stage's best its best.
  std::size_t TakeRestartStart(const std::vector<std::vector<double>>& points,
                               const PointOutcomes& o, std::int64_t generation);
  // The restarted search from points[pick] with the next restart's settings, its record in
  // StageResult.restarts and its log line.
  void StartRestartedSearch(const std::string& reason, const RestartStarts& starts,
                            const PointOutcomes& o, std::size_t pick, std::size_t m);
  // STAGE_START_BETTER found search.initial better at this speed: it becomes the start.
  void TakeInitialAsStart(double start_cost, double initial_cost);
  // RobustnessConfig.selection_scenarios: the stage's best as it is now, in its best points
  // (coordinator/final_selection.h); nothing when the selection is off.
  void NoteBest();
  // The final selection (before the validation): every recorded best point on the same
  // selection scenarios (ScenarioStream::kSelection; kind "selection" in evaluations.csv, index
  // the point's), one task per (point, scenario) in one batch; the pick becomes the stage's best
  // (StageResult.selection) and is logged with every point.
  void Select();
  // Robust evaluation: the stage's best and the hand-tuned gains on the held-out scenarios and
  // in the nominal episodes (StageResult.validation).
  void Validate();

  // The validation's batch: the tasks in order, each one's CSV kind and index, the held-out
  // scenarios and the sensitivity cases (gain, scale).
  struct ValidationBatch {
    struct Entry {
      const char* kind;
      int index;
    };
    std::vector<pb::Task> tasks;
    std::vector<Entry> entries;
    std::vector<pb::Scenario> scenarios;
    std::vector<std::pair<int, double>> cases;
  };
  ValidationBatch ValidationTasks();
  // StageResult.validation from the validation batch's results, in the batch's order.
  static pb::Validation ValidationOf(const pb::RobustnessConfig& rc, const ValidationBatch& batch,
                                     const std::vector<pb::Result>& results);
  // The robot stage (coordinator/robot_validation.h) for the next finished speed without one:
  // the sim-gate in simulation, then, when it passes, the robot's trials.
  void ValidateOnRobot();
  // The robot stage's sim-gate for these gains at out->speed(): exactly the robot's episode, in
  // simulation, and the gate's decision in *out.
  void RunSimGate(const std::vector<double>& gains, pb::RobotStageResult* out);
  // The robot's trials of gains that passed the sim-gate, their traces stored as they arrive.
  void RunRobotTrials(const std::vector<double>& gains, pb::RobotStageResult* out);
  std::uint64_t NextTaskId();
  // The training scenarios of a generation of the running stage.
  std::vector<pb::Scenario> TrainingScenarios(std::int64_t generation) const;
  // A search generation's scenario set: its training scenarios under robust evaluation, else none.
  std::vector<pb::Scenario> SearchScenarios(std::int64_t generation) const;
  // A robust point's tasks: one per scenario, then with robustness.train_from_standing the
  // nominal episode from standing; SetSize is how many that is for `scenarios`.
  std::size_t SetSize(const std::vector<pb::Scenario>& scenarios) const;
  void AddSetTasks(const std::vector<double>& x, const std::vector<pb::Scenario>& scenarios,
                   std::vector<pb::Task>* tasks);
  // The tasks of points in order: one per point, or under robust evaluation one per set task.
  std::vector<pb::Task> PointTasks(const std::vector<std::vector<double>>& points,
                                   const std::vector<pb::Scenario>& scenarios);
  // Under robust evaluation the incumbent best again on this generation's set, unless it was
  // measured on it, so that the stage's best is chosen on common scenarios: its tasks after
  // *tasks. Returns whether it added them.
  bool AddIncumbentTasks(std::int64_t generation, const std::vector<pb::Scenario>& scenarios,
                         std::vector<pb::Task>* tasks);
  // The incumbent's aggregate over results[first .. first + m) becomes the stage's best, measured
  // on the generation's set.
  void TakeIncumbent(const std::vector<pb::Result>& results, std::size_t first, std::size_t m,
                     std::int64_t generation);
  // The evaluator's results of a batch; throws std::runtime_error on a short batch.
  std::vector<pb::Result> Evaluate(const std::vector<pb::Task>& tasks);
  // Appends rows to evaluations.csv and records its new length.
  void AppendRows(const std::string& rows);
  // The aggregate of results[first .. first + count): cost = the mean cost, the first error.
  pb::Result Aggregate(const std::vector<pb::Result>& results, std::size_t first, std::size_t count,
                       pb::ScenarioSummary* summary) const;
  // A task at the running stage's speed; with a scenario (robust evaluation), and with the
  // episode's duration replaced when duration_s > 0.
  pb::Task MakeTask(const std::vector<double>& x, const pb::Scenario* scenario = nullptr,
                    double duration_s = 0);

  pb::SweepCheckpoint state_;
  // The job's episode resolved once, as every episode task carries it (control::ToTaskProto).
  pb::EpisodeConfig task_episode_;
  // The job's gait library file's content (gait_library_file), sent with every episode task.
  std::optional<pb::GaitLibrary> library_;
  std::filesystem::path out_dir_;
  Evaluator* evaluator_;
  const std::atomic<int>* stop_ = nullptr;
  std::chrono::steady_clock::time_point started_ = std::chrono::steady_clock::now();
  std::int64_t evaluations_at_start_ = 0;  // evaluations() when this process took over
  std::chrono::steady_clock::time_point last_checkpoint_{};
  std::chrono::milliseconds checkpoint_period_{1000};
};

}  // namespace ramone::coordinator

#include "coordinator/sweep.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <optional>
#include <stdexcept>
#include <vector>

#include "control/episode_params.h"
#include "control/gains.h"
#include "control/gait_library.h"
#include "control/scenario.h"
#include "control/sim_gate.h"
#include "coordinator/cmaes.h"
#include "coordinator/durable_file.h"
#include "coordinator/final_selection.h"
#include "coordinator/job_config.h"
#include "coordinator/median.h"
#include "coordinator/restart_rule.h"
#include "coordinator/robot_validation.h"
#include "coordinator/search_space.h"
#include "coordinator/stop_criteria.h"
#include "coordinator/trace_store.h"
#include "proto/textproto.h"

namespace ramone::coordinator {
namespace {

namespace fs = std::filesystem;

// The episode every episode task of the job carries: the job's episode resolved once
// (control::ToTaskProto); nothing for an analytic job. Throws ConfigError for a bad episode.
pb::EpisodeConfig TaskEpisode(const pb::JobConfig& job) {
  if (job.objective() != pb::OBJECTIVE_EPISODE && job.objective() != pb::OBJECTIVE_GAIT_DESIGN) {
    return {};
  }
  try {
    return control::ToTaskProto(control::ResolveEpisodeParams(job.episode()));
  } catch (const std::invalid_argument& e) {
    throw ConfigError(std::string("episode: ") + e.what());
  }
}

Eigen::VectorXd ToEigen(const google::protobuf::RepeatedField<double>& r) {
  Eigen::VectorXd v(r.size());
  for (int i = 0; i < r.size(); ++i) v[i] = r[i];
  return v;
}

// A stage's best: a walking episode beats one that does not walk, then the lower cost wins.
bool Better(const pb::Result& r, double cost, const pb::Result& best) {
  const bool walks = r.has_episode() && r.episode().walking();
  const bool best_walks = best.has_episode() && best.episode().walking();
  if (walks != best_walks) return walks;
  return cost < best.cost();
}

// Whether a finished stage's best walks at its own speed: the job's nominal episode (its
// validation's) for a robust stage, the best's episode otherwise.
bool StageWalks(const pb::StageResult& d) {
  if (d.has_validation()) return d.validation().best_episode().walking();
  return d.best().has_episode() && d.best().episode().walking();
}

// robustness.not_walking_penalty for each of a candidate's scenarios that does not walk, as a
// share of its mean cost (0 without the field, so what is told stays the mean cost exactly).
double NotWalkingPenalty(const pb::RobustnessConfig& r, const pb::ScenarioSummary& summary) {
  if (!r.has_not_walking_penalty() || summary.scenarios() == 0) return 0.0;
  return r.not_walking_penalty() * (summary.scenarios() - summary.walking()) /
         static_cast<double>(summary.scenarios());
}

// The job's own gait library (gait_library_file), checked against the hash it resolved to;
// nothing without one. Throws ConfigError naming gait_library_file.
std::optional<pb::GaitLibrary> JobLibrary(const pb::JobConfig& job) {
  if (!job.has_gait_library_file()) return std::nullopt;
  pb::GaitLibrary lib;
  try {
    lib = control::LoadGaitLibrary(job.gait_library_file()).proto();
  } catch (const std::exception& e) {
    throw ConfigError("gait_library_file: " + job.gait_library_file() + ": " + e.what());
  }
  const std::string hash = control::GaitLibraryHash(lib);
  if (hash != job.gait_library()) {
    throw ConfigError("gait_library_file: " + job.gait_library_file() + " has hash " + hash +
                      ", the run used " + job.gait_library());
  }
  return lib;
}

// The incumbent's CSV rows: its m tasks from `first` on, each with its own cost.
std::string IncumbentRows(double speed, std::int64_t generation, const std::vector<pb::Task>& tasks,
                          const std::vector<pb::Result>& results, std::size_t first,
                          std::size_t m) {
  std::string rows;
  for (std::size_t j = 0; j < m; ++j) {
    const std::size_t at = first + j;
    rows += CsvRow(speed, "incumbent", generation, 0, tasks[at], results[at], results[at].cost());
  }
  return rows;
}

const char* Walks(bool walking) { return walking ? "walks" : "does not walk"; }

// The validation's log line.
void LogValidation(double speed, const pb::RobustnessConfig& rc, const pb::Validation& val) {
  int sens_walk = 0;
  for (const auto& sc : val.sensitivity()) sens_walk += sc.episode().walking() ? 1 : 0;
  spdlog::info(
      "speed {:.3g}: validation walking best {}/{} hand {}/{}; {:.0f} s nominal best {} hand {}; "
      "+-{:.0f} % single coordinates walking {}/{}{}",
      speed, val.best().walking(), val.scenarios(), val.hand().walking(), val.scenarios(),
      val.duration_s(), Walks(val.best_nominal().walking()), Walks(val.hand_nominal().walking()),
      100 * rc.sensitivity_step(), sens_walk, val.sensitivity_size(),
      rc.validate_from_standing()
          ? fmt::format("; from standing best {} hand {}", Walks(val.best_standing().walking()),
                        Walks(val.hand_standing().walking()))
          : std::string());
}

// "generation 12", or "the start" for the stage's start point (-1).
std::string BestFrom(std::int64_t generation) {
  return generation < 0 ? std::string("the start") : fmt::format("generation {}", generation);
}

// The final selection's log lines: one per point, then the pick (`last`: the generation of the
// stage's best before the selection).
void LogSelection(double speed, const pb::StageResult& cur, std::int64_t last) {
  for (int i = 0; i < cur.best_points_size(); ++i) {
    const pb::BestPoint& p = cur.best_points(i);
    spdlog::info(
        "speed {:.3g}: selection point {} (best from {}): walking {}/{} mean cost {:.6g}; on its "
        "training set walking {}/{} mean cost {:.6g}",
        speed, i, BestFrom(p.generation()), p.selection().walking(), p.selection().scenarios(),
        p.selection().cost_mean(), p.training().walking(), p.training().scenarios(),
        p.training().cost_mean());
  }
  const pb::Selection& s = cur.selection();
  spdlog::info("speed {:.3g}: selection picks point {} (best from {}){}", speed, s.pick(),
               BestFrom(s.generation()),
               s.pick() + 1 == cur.best_points_size()
                   ? std::string(", the stage's last best")
                   : fmt::format(" over the stage's last best (from {})", BestFrom(last)));
}

// The CSV rows of a batch of one kind: index i, each with its own cost.
std::string KindRows(double speed, const char* kind, const std::vector<pb::Task>& tasks,
                     const std::vector<pb::Result>& results) {
  std::string rows;
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    rows += CsvRow(speed, kind, -1, static_cast<int>(i), tasks[i], results[i], results[i].cost());
  }
  return rows;
}

// A robot trial's trace into the run directory as the result arrives (coordinator/trace_store.h),
// logged; a trace that cannot be stored is logged and dropped from the result.
void StoreTrialTrace(const fs::path& out_dir, const pb::Task& task, uint32_t attempt,
                     pb::Result* r) {
  try {
    const std::size_t wire_bytes = r->trace().samples().size() + r->trace().events().size();
    if (StoreRobotTrace(out_dir, task.task_id(), attempt, r)) {
      const pb::RobotTrace& t = r->trace();
      spdlog::info(
          "robot stage: trial {} (attempt {}) from {}: trace {} ({} rows{}; {} bytes, {} "
          "compressed)",
          task.task_id(), attempt, r->worker_id(), r->trace_file(), t.rows(),
          t.row_stride() > 1 ? fmt::format(", every {}th sent", t.row_stride()) : std::string(),
          t.samples_size() + t.events_size(), wire_bytes);
    } else if (r->error().empty()) {
      spdlog::warn("robot stage: trial {} (attempt {}) from {} came without a trace{}",
                   task.task_id(), attempt, r->worker_id(),
                   r->trace_file().empty() ? "" : " (the worker kept " + r->trace_file() + ")");
    }
  } catch (const std::exception& e) {
    spdlog::error("robot stage: the trace of trial {} (attempt {}) from {} is not stored: {}",
                  task.task_id(), attempt, r->worker_id(), e.what());
    r->clear_trace();
  }
}

}  // namespace

Sweep::Sweep(const pb::JobConfig& resolved, fs::path out_dir, Evaluator* evaluator)
    : out_dir_(std::move(out_dir)), evaluator_(evaluator) {
  *state_.mutable_config() = resolved;
  task_episode_ = TaskEpisode(resolved);
  library_ = JobLibrary(resolved);
  state_.set_stage(0);
  state_.set_next_task_id(1);
  fs::create_directories(out_dir_);
  WriteFileDurably(out_dir_ / kConfigFile, ToTextproto(resolved));
  const std::string header = CsvHeader(resolved);
  WriteFileDurably(out_dir_ / kEvaluationsFile, header);
  state_.set_csv_bytes(header.size());
}

pb::SweepCheckpoint Sweep::LoadCheckpoint(const fs::path& dir) {
  return coordinator::LoadCheckpoint(dir);
}

Sweep::Sweep(const pb::SweepCheckpoint& checkpoint, fs::path out_dir, Evaluator* evaluator)
    : state_(checkpoint), out_dir_(std::move(out_dir)), evaluator_(evaluator) {
  // Drop rows written after the checkpoint; they will be evaluated again, identically.
  const fs::path csv = out_dir_ / kEvaluationsFile;
  if (!fs::exists(csv) || fs::file_size(csv) < state_.csv_bytes()) {
    throw std::runtime_error("--resume: " + csv.string() +
                             " is missing or shorter than the checkpoint");
  }
  fs::resize_file(csv, state_.csv_bytes());
  evaluations_at_start_ = evaluations();
  task_episode_ = TaskEpisode(state_.config());
  library_ = JobLibrary(state_.config());
}

pb::Task Sweep::MakeTask(const std::vector<double>& x, const pb::Scenario* scenario,
                         double duration_s) {
  pb::Task t;
  t.set_task_id(state_.next_task_id());
  state_.set_next_task_id(state_.next_task_id() + 1);
  t.set_job_id(state_.config().job_id());
  t.set_objective(state_.config().objective());
  for (double v : x) t.add_x(v);
  t.set_speed(state_.current().speed());
  const pb::Objective objective = state_.config().objective();
  if (objective == pb::OBJECTIVE_EPISODE || objective == pb::OBJECTIVE_GAIT_DESIGN) {
    *t.mutable_episode() = task_episode_;
    if (duration_s > 0) t.mutable_episode()->set_duration_s(duration_s);
    *t.mutable_model() = state_.config().model();
    t.set_gait_library(state_.config().gait_library());
    if (library_) *t.mutable_library() = *library_;
  }
  if (state_.config().has_codesign()) *t.mutable_codesign() = state_.config().codesign();
  if (objective == pb::OBJECTIVE_GAIT_DESIGN) {
    *t.mutable_gait_design() = StageGaitDesign(state_.config(), state_.current().speed());
  }
  if (scenario) *t.mutable_scenario() = *scenario;
  return t;
}

std::vector<pb::Scenario> Sweep::TrainingScenarios(std::int64_t generation) const {
  const pb::JobConfig& c = state_.config();
  return control::DrawScenarios(c.robustness(), c.seed(), state_.current().speed(), generation,
                                c.robustness().scenarios(), control::ScenarioStream::kTraining);
}

pb::Result Sweep::Aggregate(const std::vector<pb::Result>& results, std::size_t first,
                            std::size_t count, pb::ScenarioSummary* summary) const {
  const std::vector<pb::Result> part(results.begin() + static_cast<std::ptrdiff_t>(first),
                                     results.begin() + static_cast<std::ptrdiff_t>(first + count));
  *summary = control::Summarize(part);
  pb::Result r;
  r.set_job_id(state_.config().job_id());
  r.set_cost(summary->cost_mean());
  for (const auto& p : part) {
    if (!p.error().empty()) {
      r.set_error(p.error());
      break;
    }
  }
  return r;
}

void Sweep::StartStage() {
  const pb::JobConfig& c = state_.config();
  const int k = state_.stage();
  const StageSettings s = StageFor(c, k);
  const SearchSpace space(c.search());
  pb::StageResult* cur = state_.mutable_current();
  cur->Clear();
  cur->set_speed(s.speed);
  cur->set_seed(s.seed);

  // Start from the nearest finished speed's best, else from search.initial.
  const pb::StageResult* from = nullptr;
  for (const auto& d : state_.done()) {
    if (!from || std::abs(d.speed() - s.speed) < std::abs(from->speed() - s.speed)) from = &d;
  }
  std::string origin = "search.initial";
  if (!s.start.empty()) {
    for (double v : s.start) cur->add_start(v);
    origin = "its speed override's start";
  } else if (from) {
    cur->mutable_start()->CopyFrom(from->best_x());
    origin = fmt::format("the best of {:.3g} m/s", from->speed());
  } else {
    cur->mutable_start()->CopyFrom(c.search().initial());
  }
  spdlog::info("speed {:.3g}: stage {}/{}, starting from {}", s.speed, k + 1, c.speeds_size(),
               origin);

  // The initial (hand-tuned) point and the stage's start point at this speed, in one batch; the
  // start is the stage's first best, so a stage never reports worse than where it began.
  const std::vector<double> x0(c.search().initial().begin(), c.search().initial().end());
  const std::vector<double> xs(cur->start().begin(), cur->start().end());
  std::vector<std::vector<double>> points;
  std::vector<const char*> kinds;
  if (c.evaluate_initial()) {
    points.push_back(x0);
    kinds.push_back("initial");
  }
  if (!c.evaluate_initial() || xs != x0) {
    points.push_back(xs);
    kinds.push_back("start");
  }
  if (c.has_robustness()) {
    StartRobustStage(points, kinds);
  } else {
    StartNominalStage(points, kinds);
  }
  Cmaes es(s.params, space.FromBox(space.ToSearch(ToEigen(cur->start()))), s.sigma0, s.seed);
  *state_.mutable_cmaes() = es.State();
}

void Sweep::StartRobustStage(const std::vector<std::vector<double>>& points,
                             const std::vector<const char*>& kinds) {
  // Each point over generation 0's training scenarios, the set the first candidates meet.
  const pb::JobConfig& c = state_.config();
  pb::StageResult* cur = state_.mutable_current();
  const double speed = cur->speed();
  const std::vector<pb::Scenario> scenarios = TrainingScenarios(0);
  const std::size_t m = SetSize(scenarios);
  const std::vector<pb::Task> tasks = PointTasks(points, scenarios);
  const auto results = Evaluate(tasks);
  std::string rows;
  std::vector<pb::Result> aggs(points.size());
  std::vector<pb::ScenarioSummary> summaries(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    aggs[i] = Aggregate(results, i * m, m, &summaries[i]);
    for (std::size_t j = 0; j < m; ++j) {
      rows += CsvRow(speed, kinds[i], -1, static_cast<int>(i), tasks[i * m + j], results[i * m + j],
                     aggs[i].cost());
    }
    spdlog::info("speed {:.3g}: {} point mean cost {:.6g}, walking {}/{}", speed, kinds[i],
                 aggs[i].cost(), summaries[i].walking(), summaries[i].scenarios());
  }
  if (c.evaluate_initial()) *cur->mutable_initial_training() = summaries.front();
  // The start (the last point) unless search.initial is strictly better on the same scenarios.
  std::size_t pick = points.size() - 1;
  if (c.stage_start() == pb::STAGE_START_BETTER && points.size() == 2 &&
      control::BetterSummary(summaries[0], summaries[1])) {
    pick = 0;
    TakeInitialAsStart(aggs[1].cost(), aggs[0].cost());
  }
  *cur->mutable_best() = aggs[pick];
  *cur->mutable_best_training() = summaries[pick];
  cur->set_search_walked(summaries[pick].walking() > 0);
  AppendRows(rows);
  cur->mutable_best_x()->CopyFrom(cur->start());
  cur->set_best_generation(-1);
  cur->set_best_scenario_set(0);
  if (!cur->best().error().empty() || std::isnan(cur->best().cost())) {
    cur->mutable_best()->set_cost(std::numeric_limits<double>::infinity());
  }
  NoteBest();
}

void Sweep::TakeInitialAsStart(double start_cost, double initial_cost) {
  const pb::JobConfig& c = state_.config();
  pb::StageResult* cur = state_.mutable_current();
  spdlog::info(
      "speed {:.3g}: starting from search.initial instead, better here than the neighbour's "
      "best (cost {:.6g} against {:.6g})",
      cur->speed(), initial_cost, start_cost);
  cur->mutable_start()->CopyFrom(c.search().initial());
}

void Sweep::StartNominalStage(const std::vector<std::vector<double>>& points,
                              const std::vector<const char*>& kinds) {
  const pb::JobConfig& c = state_.config();
  pb::StageResult* cur = state_.mutable_current();
  struct {
    double speed;
  } s{cur->speed()};
  std::vector<pb::Task> tasks;
  for (const auto& x : points) tasks.push_back(MakeTask(x));
  const auto results = Evaluate(tasks);
  std::string rows;
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    rows +=
        CsvRow(s.speed, kinds[i], -1, static_cast<int>(i), tasks[i], results[i], results[i].cost());
    const pb::Result& r = results[i];
    spdlog::info("speed {:.3g}: {} point cost {:.6g}{}", s.speed, kinds[i], r.cost(),
                 r.has_episode()
                     ? fmt::format(" (walking {}, fell {}, speed {:.3f})", r.episode().walking(),
                                   r.episode().fell(), r.episode().mean_speed())
                     : std::string());
  }
  AppendRows(rows);
  if (c.evaluate_initial()) *cur->mutable_initial() = results.front();
  // The start (the last point) unless search.initial is strictly better.
  std::size_t pick = results.size() - 1;
  if (c.stage_start() == pb::STAGE_START_BETTER && results.size() == 2 &&
      Better(results[0], results[0].cost(), results[1])) {
    pick = 0;
    TakeInitialAsStart(results[1].cost(), results[0].cost());
  }
  *cur->mutable_best() = results[pick];
  cur->set_search_walked(results[pick].has_episode() && results[pick].episode().walking());
  cur->mutable_best_x()->CopyFrom(cur->start());
  if (!cur->best().error().empty() || std::isnan(cur->best().cost())) {
    cur->mutable_best()->set_cost(std::numeric_limits<double>::infinity());
  }
}

// A generation's search, candidates, their tasks (m per candidate) and results.
struct Sweep::Generation {
  Cmaes& es;
  const SearchSpace& space;
  const std::vector<Candidate>& candidates;
  const std::vector<pb::Task>& tasks;
  const std::vector<pb::Result>& results;
  double speed;
  std::int64_t generation;
  std::size_t m;  // tasks per candidate
};

// A generation's tally: its CSV rows, the candidates' costs (as measured, without what is added to
// the told cost), their falls, errors (with the first error) and, robust, walking episodes.
struct Sweep::GenerationTally {
  std::string rows;
  std::vector<double> costs;
  int falls = 0, errors = 0, walking = 0;
  std::string first_error;
};

bool Sweep::RunGeneration() {
  const pb::JobConfig& c = state_.config();
  const StageSettings s = RunningSearch(c, state_.stage(), state_.current());
  const SearchSpace space(c.search());
  Cmaes es(state_.cmaes());
  const auto t0 = std::chrono::steady_clock::now();
  // Generations of the stage's earlier searches (restarts): the stage's generation numbers the
  // scenario sets, the CSV rows and the best's generation across all its searches.
  const std::int64_t before = GenerationsBefore(state_.current());

  // Ask, evaluate at the point mapped into the box, tell (with the bound penalty if any). Under
  // robust evaluation each candidate is M tasks, one per scenario of this generation's set,
  // and its result is their aggregate (the mean cost).
  const bool robust = c.has_robustness();
  const std::int64_t generation = before + es.generation();
  const std::vector<Candidate> candidates = es.Ask();
  const std::vector<pb::Scenario> scenarios = SearchScenarios(generation);
  const std::size_t m = robust ? SetSize(scenarios) : 1;
  std::vector<std::vector<double>> points;
  for (const auto& cand : candidates) {
    const Eigen::VectorXd k = space.ToNatural(cand.x);
    points.emplace_back(k.data(), k.data() + k.size());
  }
  std::vector<pb::Task> tasks = PointTasks(points, scenarios);
  const bool incumbent = AddIncumbentTasks(generation, scenarios, &tasks);
  const std::vector<pb::Result> results = Evaluate(tasks);

  if (incumbent) TakeIncumbent(results, candidates.size() * m, m, generation);
  GenerationTally tally;
  const Generation g{es, space, candidates, tasks, results, s.speed, generation, m};
  if (robust) {
    TellRobust(g, &tally);
  } else {
    TellNominal(g, &tally);
  }
  if (incumbent) {
    tally.rows += IncumbentRows(s.speed, generation, tasks, results, candidates.size() * m, m);
  }
  AppendRows(tally.rows);
  pb::StageResult* cur = state_.mutable_current();
  cur->set_evaluations(cur->evaluations() + static_cast<std::int64_t>(candidates.size()));
  cur->set_generations(before + es.generation());

  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  LogGeneration(tally, es, s.speed, generation, candidates.size() * m,
                static_cast<double>(tasks.size()) / std::max(seconds, 1e-9));
  // Nothing of this stage has succeeded (its best is still an error): the job cannot run.
  if (!cur->best().error().empty() && tally.errors == static_cast<int>(candidates.size() * m)) {
    throw std::runtime_error(fmt::format(
        "speed {:.3g}: every evaluation of this stage came back with an error ({} so far), "
        "e.g. \"{}\"; stopping (results.json holds only the stages before it)",
        s.speed, cur->evaluations(), tally.first_error));
  }
  *state_.mutable_cmaes() = es.State();
  return StopOrRestart(s, es);
}

void Sweep::TellRobust(const Generation& g, GenerationTally* tally) {
  pb::StageResult* cur = state_.mutable_current();
  const std::vector<pb::Result>& results = g.results;
  const std::size_t m = g.m;
  for (std::size_t i = 0; i < g.candidates.size(); ++i) {
    const Candidate& cand = g.candidates[i];
    pb::ScenarioSummary summary;
    const pb::Result agg = Aggregate(results, i * m, m, &summary);
    tally->falls += summary.falls();
    tally->walking += summary.walking();
    tally->errors += summary.errors();
    for (std::size_t j = 0; j < m && tally->first_error.empty(); ++j) {
      tally->first_error = results[i * m + j].error();
    }
    const double cost = agg.cost();
    const double told =
        cost + g.space.Penalty(cand.x) + NotWalkingPenalty(state_.config().robustness(), summary);
    tally->costs.push_back(cost);
    for (std::size_t j = 0; j < m; ++j) {
      tally->rows += CsvRow(g.speed, "cma", g.generation, cand.index, g.tasks[i * m + j],
                            results[i * m + j], told);
    }
    if (summary.walking() > 0) cur->set_search_walked(true);
    if (control::BetterSummary(summary, cur->best_training())) {
      *cur->mutable_best() = agg;
      *cur->mutable_best_training() = summary;
      cur->mutable_best_x()->CopyFrom(g.tasks[i * m].x());
      cur->set_best_generation(g.generation);
      cur->set_best_scenario_set(g.generation);
      NoteBest();
    }
    g.es.Tell(cand.generation, cand.index, told);
  }
}

void Sweep::TellNominal(const Generation& g, GenerationTally* tally) {
  pb::StageResult* cur = state_.mutable_current();
  for (std::size_t i = 0; i < g.candidates.size(); ++i) {
    const Candidate& cand = g.candidates[i];
    const pb::Result& r = g.results[i];
    double cost = r.cost();
    if (!r.error().empty() || std::isnan(cost)) {
      if (tally->errors == 0) tally->first_error = r.error().empty() ? "cost NaN" : r.error();
      ++tally->errors;
      cost = std::numeric_limits<double>::infinity();
    }
    if (r.has_episode() && r.episode().fell()) ++tally->falls;
    const double told = cost + g.space.Penalty(cand.x);
    tally->costs.push_back(cost);
    tally->rows += CsvRow(g.speed, "cma", g.generation, cand.index, g.tasks[i], r, told);
    if (r.has_episode() && r.episode().walking()) cur->set_search_walked(true);
    if (Better(r, cost, cur->best())) {
      *cur->mutable_best() = r;
      cur->mutable_best_x()->CopyFrom(g.tasks[i].x());
    }
    g.es.Tell(cand.generation, cand.index, told);
  }
}

void Sweep::LogGeneration(const GenerationTally& tally, const Cmaes& es, double speed,
                          std::int64_t generation, std::size_t episodes,
                          double episodes_per_second) const {
  const pb::StageResult& cur = state_.current();
  const bool robust = state_.config().has_robustness();
  spdlog::info(
      "stage {}/{} speed {:.3g} gen {:4d}: best {:.6g} median {:.6g} (stage best {:.6g}{}) sigma "
      "{:.4g} falls {}/{}{}{} | {:.1f} episodes/s | {}",
      state_.stage() + 1, state_.config().speeds_size(), speed, generation,
      *std::min_element(tally.costs.begin(), tally.costs.end()), Median(tally.costs),
      cur.best().cost(),
      robust ? fmt::format(", walking {}/{}", cur.best_training().walking(),
                           cur.best_training().scenarios())
             : std::string(),
      es.sigma(), tally.falls, episodes, robust ? fmt::format(" walking {}", tally.walking) : "",
      tally.errors ? fmt::format(" errors {}", tally.errors) : std::string(), episodes_per_second,
      ProgressLine());
  if (tally.errors) {
    spdlog::warn("speed {:.3g}: {} evaluations came back with an error, e.g. {}", speed,
                 tally.errors, tally.first_error);
  }
}

bool Sweep::StopOrRestart(const StageSettings& s, const Cmaes& es) {
  const pb::JobConfig& c = state_.config();
  pb::StageResult* cur = state_.mutable_current();
  std::optional<StopReason> stop = CheckStop(s.stop, es);
  if (const auto why = RestartReason(c, state_.stage(), *cur, es.generation(), stop)) {
    Restart(*why);
    return false;
  }
  if (!stop) return false;
  // The budgets count every search of the stage: say so in the stage's own numbers.
  if (cur->restarts_size() > 0 && stop->name == "max_evaluations") {
    stop->reason = fmt::format("{} evaluations of the stage's {} searches reached the budget of {}",
                               cur->evaluations(), cur->restarts_size() + 1,
                               StageFor(c, state_.stage()).stop.max_evaluations);
  } else if (cur->restarts_size() > 0 && stop->name == "max_generations") {
    stop->reason = fmt::format("{} generations of the stage's {} searches reached the limit",
                               cur->generations(), cur->restarts_size() + 1);
  }
  cur->set_stop_name(stop->name);
  cur->set_stop_reason(stop->reason);
  spdlog::info("speed {:.3g}: stopped by {} ({}) after {} evaluations, best cost {:.6g}", s.speed,
               stop->name, stop->reason, cur->evaluations(), cur->best().cost());
  return true;
}

void Sweep::Restart(const std::string& reason) {
  const pb::JobConfig& c = state_.config();
  pb::StageResult* cur = state_.mutable_current();
  const double speed = cur->speed();
  const std::int64_t generation = cur->generations();  // the new search's first
  const int restart = cur->restarts_size() + 1;
  const RestartStarts starts = StartsOfRestart(speed);
  // Under robust evaluation each point meets the new search's first scenario set, and so does
  // the incumbent best (unless it was measured on that set), so that they compare on equal terms.
  const std::vector<pb::Scenario> scenarios = SearchScenarios(generation);
  const std::size_t m = c.has_robustness() ? SetSize(scenarios) : 1;
  std::vector<pb::Task> tasks = PointTasks(starts.points, scenarios);
  const bool incumbent = AddIncumbentTasks(generation, scenarios, &tasks);
  spdlog::info("speed {:.3g}: restart {}/{} ({}): {}; evaluating {} at this speed", speed, restart,
               c.restart().max_restarts(), pb::RestartRule_Name(c.restart().rule()), reason,
               starts.origins.size() == 2 ? starts.origins[0] + " and " + starts.origins[1]
                                          : starts.origins[0]);
  const std::vector<pb::Result> results = Evaluate(tasks);

  const std::size_t n = starts.points.size();
  if (incumbent) TakeIncumbent(results, n * m, m, generation);
  const PointOutcomes o = Outcomes(results, n, m);
  std::string rows;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < m; ++j) {
      rows += CsvRow(speed, "restart", generation, static_cast<int>(i), tasks[i * m + j],
                     results[i * m + j], o.outcome[i].cost());
    }
  }
  if (incumbent) rows += IncumbentRows(speed, generation, tasks, results, n * m, m);
  AppendRows(rows);

  const std::size_t pick = TakeRestartStart(starts.points, o, generation);
  StartRestartedSearch(reason, starts, o, pick, m);
}

Sweep::RestartStarts Sweep::StartsOfRestart(double speed) const {
  const pb::JobConfig& c = state_.config();
  RestartStarts starts{
      {std::vector<double>(c.search().initial().begin(), c.search().initial().end())},
      {"search.initial"}};
  const pb::StageResult* from = nullptr;
  for (const auto& d : state_.done()) {
    if (!StageWalks(d)) continue;
    if (!from || std::abs(d.speed() - speed) < std::abs(from->speed() - speed)) from = &d;
  }
  if (from) {
    std::vector<double> x(from->best_x().begin(), from->best_x().end());
    if (x != starts.points.front()) {
      starts.points.push_back(std::move(x));
      starts.origins.push_back(fmt::format("the best of {:.3g} m/s", from->speed()));
    }
  }
  return starts;
}

Sweep::PointOutcomes Sweep::Outcomes(const std::vector<pb::Result>& results, std::size_t n,
                                     std::size_t m) const {
  const bool robust = state_.config().has_robustness();
  PointOutcomes o{std::vector<pb::Result>(n), std::vector<pb::ScenarioSummary>(n),
                  std::vector<int>(n, 0)};
  for (std::size_t i = 0; i < n; ++i) {
    if (robust) {
      o.outcome[i] = Aggregate(results, i * m, m, &o.summaries[i]);
      o.walking[i] = o.summaries[i].walking();
    } else {
      o.outcome[i] = results[i];
      o.walking[i] = results[i].has_episode() && results[i].episode().walking() ? 1 : 0;
    }
    if (!o.outcome[i].error().empty() || std::isnan(o.outcome[i].cost())) {
      o.outcome[i].set_cost(std::numeric_limits<double>::infinity());
    }
  }
  return o;
}

std::size_t Sweep::TakeRestartStart(const std::vector<std::vector<double>>& points,
                                    const PointOutcomes& o, std::int64_t generation) {
  const bool robust = state_.config().has_robustness();
  pb::StageResult* cur = state_.mutable_current();
  // The neighbour's best unless search.initial is strictly better; either may become the
  // stage's best.
  const bool initial_better =
      points.size() == 2 && (robust ? control::BetterSummary(o.summaries[0], o.summaries[1])
                                    : Better(o.outcome[0], o.outcome[0].cost(), o.outcome[1]));
  const std::size_t pick = points.size() == 2 && !initial_better ? 1 : 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const bool improves = robust ? control::BetterSummary(o.summaries[i], cur->best_training())
                                 : Better(o.outcome[i], o.outcome[i].cost(), cur->best());
    if (!improves) continue;
    *cur->mutable_best() = o.outcome[i];
    cur->mutable_best_x()->Assign(points[i].begin(), points[i].end());
    if (robust) {
      *cur->mutable_best_training() = o.summaries[i];
      cur->set_best_generation(generation);
      cur->set_best_scenario_set(generation);
      NoteBest();
    }
  }
  cur->set_search_walked(o.walking[pick] > 0);
  return pick;
}

void Sweep::StartRestartedSearch(const std::string& reason, const RestartStarts& starts,
                                 const PointOutcomes& o, std::size_t pick, std::size_t m) {
  const pb::JobConfig& c = state_.config();
  const SearchSpace space(c.search());
  pb::StageResult* cur = state_.mutable_current();
  const double speed = cur->speed();
  const std::int64_t generation = cur->generations();
  const int restart = cur->restarts_size() + 1;
  const StageSettings next = SearchSettings(StageFor(c, state_.stage()), c.restart(), restart);
  const std::vector<double>& x = starts.points[pick];
  const Eigen::VectorXd start =
      Eigen::Map<const Eigen::VectorXd>(x.data(), static_cast<Eigen::Index>(x.size()));
  const Cmaes es(next.params, space.FromBox(space.ToSearch(start)), next.sigma0, next.seed);
  *state_.mutable_cmaes() = es.State();

  pb::StageRestart* record = cur->add_restarts();
  record->set_generation(static_cast<std::int32_t>(generation));
  record->set_evaluations(static_cast<std::int32_t>(cur->evaluations()));
  record->set_reason(reason);
  record->set_origin(starts.origins[pick]);
  record->mutable_start()->Assign(x.begin(), x.end());
  if (std::isfinite(o.outcome[pick].cost())) record->set_start_cost(o.outcome[pick].cost());
  record->set_start_walking(o.walking[pick]);
  record->set_start_episodes(static_cast<std::int32_t>(m));
  record->set_lambda(next.params.lambda);
  record->set_mu(next.params.mu);
  record->set_sigma0(next.sigma0);
  spdlog::info(
      "speed {:.3g}: restart {} from {} (cost {:.6g}, walking {}/{}{}), lambda {} mu {} sigma0 "
      "{:.3g}, from the stage's generation {} ({} of {} evaluations used)",
      speed, restart, starts.origins[pick], o.outcome[pick].cost(), o.walking[pick], m,
      starts.points.size() == 2
          ? fmt::format("; {}: cost {:.6g}, walking {}/{}", starts.origins[1 - pick],
                        o.outcome[1 - pick].cost(), o.walking[1 - pick], m)
          : std::string(),
      next.params.lambda, next.params.mu, next.sigma0, generation, cur->evaluations(),
      StageFor(c, state_.stage()).stop.max_evaluations);
}

std::vector<pb::Scenario> Sweep::SearchScenarios(std::int64_t generation) const {
  return state_.config().has_robustness() ? TrainingScenarios(generation)
                                          : std::vector<pb::Scenario>{};
}

std::vector<pb::Task> Sweep::PointTasks(const std::vector<std::vector<double>>& points,
                                        const std::vector<pb::Scenario>& scenarios) {
  const bool robust = state_.config().has_robustness();
  std::vector<pb::Task> tasks;
  for (const auto& x : points) {
    if (robust) {
      AddSetTasks(x, scenarios, &tasks);
    } else {
      tasks.push_back(MakeTask(x));
    }
  }
  return tasks;
}

bool Sweep::AddIncumbentTasks(std::int64_t generation, const std::vector<pb::Scenario>& scenarios,
                              std::vector<pb::Task>* tasks) {
  const pb::StageResult& cur = state_.current();
  if (!state_.config().has_robustness() || cur.best_scenario_set() == generation) return false;
  const std::vector<double> x(cur.best_x().begin(), cur.best_x().end());
  AddSetTasks(x, scenarios, tasks);
  return true;
}

std::size_t Sweep::SetSize(const std::vector<pb::Scenario>& scenarios) const {
  return scenarios.size() + (state_.config().robustness().train_from_standing() ? 1 : 0);
}

void Sweep::AddSetTasks(const std::vector<double>& x, const std::vector<pb::Scenario>& scenarios,
                        std::vector<pb::Task>* tasks) {
  for (const auto& sc : scenarios) tasks->push_back(MakeTask(x, &sc));
  if (state_.config().robustness().train_from_standing()) {
    pb::Task t = MakeTask(x);
    t.mutable_episode()->set_start(pb::START_STANDING);
    tasks->push_back(std::move(t));
  }
}

void Sweep::TakeIncumbent(const std::vector<pb::Result>& results, std::size_t first, std::size_t m,
                          std::int64_t generation) {
  pb::StageResult* cur = state_.mutable_current();
  pb::ScenarioSummary summary;
  *cur->mutable_best() = Aggregate(results, first, m, &summary);
  *cur->mutable_best_training() = summary;
  cur->set_best_scenario_set(generation);
  NoteBest();
}

void Sweep::NoteBest() {
  const pb::RobustnessConfig& rc = state_.config().robustness();
  if (SelectionOn(rc)) RecordBestPoint(rc.selection_points(), state_.mutable_current());
}

std::vector<pb::Result> Sweep::Evaluate(const std::vector<pb::Task>& tasks) {
  std::vector<pb::Result> results = evaluator_->EvaluateBatch(tasks);
  if (results.size() != tasks.size()) throw std::runtime_error("evaluator returned a short batch");
  return results;
}

void Sweep::AppendRows(const std::string& rows) {
  AppendCsv(out_dir_ / kEvaluationsFile, rows);
  state_.set_csv_bytes(fs::file_size(out_dir_ / kEvaluationsFile));
}

void Sweep::CheckStopFlag() {
  if (stop_ == nullptr || stop_->load() == 0) return;
  WriteCheckpoint(true);  // between generations the state is whole
  throw Interrupted(stop_->load());
}

std::int64_t Sweep::evaluations() const {
  std::int64_t n = state_.has_current() ? state_.current().evaluations() : 0;
  for (const auto& d : state_.done()) n += d.evaluations();
  return n;
}

std::int64_t Sweep::budget() const {
  const pb::JobConfig& c = state_.config();
  std::int64_t total = 0;
  for (int k = 0; k < c.speeds_size(); ++k) {
    if (k < state_.done_size()) {
      total += state_.done(k).evaluations();
      continue;
    }
    const StageSettings s = StageFor(c, k);
    const std::int64_t lambda = s.params.lambda;
    std::int64_t generations = (s.stop.max_evaluations + lambda - 1) / lambda;
    if (s.stop.max_generations > 0) generations = std::min(generations, s.stop.max_generations);
    total += generations * lambda;
  }
  return total;
}

// "evaluations 120/16080, at most 1h02m left at this rate"
std::string Sweep::ProgressLine() const {
  const std::int64_t done = evaluations(), total = budget();
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
  const std::int64_t here = done - evaluations_at_start_;
  std::string left = "time left unknown";
  if (here > 0 && seconds > 0) {
    const double s = static_cast<double>(total - done) * seconds / static_cast<double>(here);
    const auto whole = static_cast<std::int64_t>(s + 0.5);
    left = whole >= 3600 ? fmt::format("at most {}h{:02d}m left", whole / 3600, whole % 3600 / 60)
           : whole >= 60 ? fmt::format("at most {}m{:02d}s left", whole / 60, whole % 60)
                         : fmt::format("at most {}s left", whole);
  }
  return fmt::format("evaluations {}/{}, {}", done, total, left);
}

void Sweep::Select() {
  const pb::JobConfig& c = state_.config();
  const pb::RobustnessConfig& rc = c.robustness();
  pb::StageResult* cur = state_.mutable_current();
  const double speed = cur->speed();
  // Every recorded point on the same scenarios of the selection stream, in one batch.
  const std::vector<pb::Scenario> scenarios = control::DrawScenarios(
      rc, c.seed(), speed, 0, rc.selection_scenarios(), control::ScenarioStream::kSelection);
  const std::size_t m = SetSize(scenarios);
  std::vector<std::vector<double>> points;
  for (const pb::BestPoint& p : cur->best_points()) points.emplace_back(p.x().begin(), p.x().end());
  const std::vector<pb::Task> tasks = PointTasks(points, scenarios);
  spdlog::info(
      "speed {:.3g}: final selection among the stage's last {} best points on {} "
      "selection scenarios ({} episodes)",
      speed, points.size(), scenarios.size(), tasks.size());
  const std::vector<pb::Result> results = Evaluate(tasks);
  std::string rows;
  std::vector<pb::ScenarioSummary> summaries(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto first = results.begin() + static_cast<std::ptrdiff_t>(i * m);
    summaries[i] = control::Summarize({first, first + static_cast<std::ptrdiff_t>(m)});
    for (std::size_t j = 0; j < m; ++j) {
      const std::size_t at = i * m + j;
      rows += CsvRow(speed, "selection", -1, static_cast<int>(i), tasks[at], results[at],
                     results[at].cost());
    }
  }
  AppendRows(rows);
  const std::int64_t last = cur->best_generation();
  TakeSelection(summaries, static_cast<int>(scenarios.size()), cur);
  LogSelection(speed, *cur, last);
}

void Sweep::Validate() {
  const pb::RobustnessConfig& rc = state_.config().robustness();
  pb::StageResult* cur = state_.mutable_current();
  const double speed = cur->speed();
  const ValidationBatch batch = ValidationTasks();
  spdlog::info("speed {:.3g}: validating the best and the hand-tuned gains ({} episodes)", speed,
               batch.tasks.size());
  const std::vector<pb::Result> results = Evaluate(batch.tasks);
  std::string rows;
  for (std::size_t i = 0; i < batch.tasks.size(); ++i) {
    rows += CsvRow(speed, batch.entries[i].kind, -1, batch.entries[i].index, batch.tasks[i],
                   results[i], results[i].cost());
  }
  AppendRows(rows);
  *cur->mutable_validation() = ValidationOf(rc, batch, results);
  LogValidation(speed, rc, cur->validation());
}

Sweep::ValidationBatch Sweep::ValidationTasks() {
  const pb::JobConfig& c = state_.config();
  const pb::RobustnessConfig& rc = c.robustness();
  const pb::StageResult& cur = state_.current();
  ValidationBatch b;
  b.scenarios = control::DrawScenarios(rc, c.seed(), cur.speed(), 0, rc.validation_scenarios(),
                                       control::ScenarioStream::kValidation);
  const std::vector<double> best(cur.best_x().begin(), cur.best_x().end());
  const std::vector<double> hand(c.search().initial().begin(), c.search().initial().end());
  const double long_s = rc.validation_duration_s();
  // One batch: best and hand on the held-out set, their nominal long and job-length episodes,
  // then each gain of the best alone x (1 -+ step) in the nominal long episode.
  const auto add = [&](pb::Task t, const char* kind, int index) {
    b.tasks.push_back(std::move(t));
    b.entries.push_back({kind, index});
  };
  for (int who = 0; who < 2; ++who) {
    for (const auto& sc : b.scenarios) {
      add(MakeTask(who == 0 ? best : hand, &sc), "validation", who);
    }
  }
  for (int who = 0; who < 2; ++who) {
    add(MakeTask(who == 0 ? best : hand, nullptr, long_s), "nominal", who);
  }
  for (int who = 0; who < 2; ++who) add(MakeTask(who == 0 ? best : hand), "episode", who);
  if (rc.validate_from_standing()) {
    for (int who = 0; who < 2; ++who) {
      pb::Task t = MakeTask(who == 0 ? best : hand, nullptr, long_s);
      t.mutable_episode()->set_start(pb::START_STANDING);
      add(std::move(t), "standing", who);
    }
  }
  if (rc.sensitivity()) {
    for (int g = 0; g < static_cast<int>(best.size()); ++g) {
      for (double scale : {1.0 - rc.sensitivity_step(), 1.0 + rc.sensitivity_step()}) {
        std::vector<double> x = best;
        x[g] *= scale;
        pb::Task t = MakeTask(x, nullptr, long_s);
        // A co-design's changed gain runs on the best point's gait (the library's), not on a
        // gait whose orbit was found with the changed gain.
        if (t.has_codesign() && g < control::kGainCount) {
          for (int i = 0; i < control::kGainCount; ++i) t.add_design_gains(best[i]);
        }
        add(std::move(t), "sensitivity", static_cast<int>(b.cases.size()));
        b.cases.emplace_back(g, scale);
      }
    }
  }
  return b;
}

pb::Validation Sweep::ValidationOf(const pb::RobustnessConfig& rc, const ValidationBatch& batch,
                                   const std::vector<pb::Result>& results) {
  const std::size_t v = batch.scenarios.size();
  pb::Validation val;
  val.set_scenarios(static_cast<int>(v));
  val.set_duration_s(rc.validation_duration_s());
  *val.mutable_best() =
      control::Summarize({results.begin(), results.begin() + static_cast<long>(v)});
  *val.mutable_hand() = control::Summarize(
      {results.begin() + static_cast<long>(v), results.begin() + static_cast<long>(2 * v)});
  std::size_t at = 2 * v;
  *val.mutable_best_nominal() = results[at++].episode();
  *val.mutable_hand_nominal() = results[at++].episode();
  *val.mutable_best_episode() = results[at++].episode();
  *val.mutable_hand_episode() = results[at++].episode();
  if (rc.validate_from_standing()) {
    *val.mutable_best_standing() = results[at++].episode();
    *val.mutable_hand_standing() = results[at++].episode();
  }
  for (const auto& [g, scale] : batch.cases) {
    pb::SensitivityCase* sc = val.add_sensitivity();
    sc->set_gain(g);
    sc->set_scale(scale);
    *sc->mutable_episode() = results[at++].episode();
  }
  return val;
}

pb::SweepCheckpoint Sweep::Run() {
  while (state_.stage() < state_.config().speeds_size()) {
    CheckStopFlag();
    if (!state_.has_current() || state_.cmaes().dim() == 0) {
      StartStage();
      WriteCheckpoint(false);
      CheckStopFlag();
    }
    // A stage whose search stopped (its stop reason set) but whose validation had not run when
    // the stop flag came resumes at the validation.
    if (!state_.current().stop_name().empty() || RunGeneration()) {
      if (state_.config().has_robustness()) {
        // The validation is a long batch: a stop asked for during the last generation is
        // honoured before it, at a checkpoint that holds the finished search.
        CheckStopFlag();
        if (SelectionOn(state_.config().robustness()) && !state_.current().has_selection()) {
          Select();
          // Kept: a resumed run goes on with the validation of the point picked.
          WriteCheckpoint(true);
          CheckStopFlag();
        }
        Validate();
      }
      *state_.add_done() = state_.current();
      state_.clear_current();
      state_.clear_cmaes();
      state_.set_stage(state_.stage() + 1);
      WriteResults();
      WriteCheckpoint(true);
    } else {
      WriteCheckpoint(false);
    }
  }
  while (state_.config().has_robot_validation() && state_.robot_size() < state_.done_size()) {
    CheckStopFlag();
    ValidateOnRobot();
    WriteResults();
    WriteCheckpoint(true);
  }
  WriteResults();
  return state_;
}

void Sweep::ValidateOnRobot() {
  const pb::StageResult& d = state_.done(state_.robot_size());
  const std::vector<double> gains(d.best_x().begin(), d.best_x().end());
  pb::RobotStageResult out;
  out.set_speed(d.speed());
  for (double g : gains) out.add_gains(g);
  RunSimGate(gains, &out);
  if (!out.gate().passed()) {
    out.set_skipped("the sim-gate was not passed: " + out.gate().evidence());
    SummarizeTrials({}, &out);  // no trial: no measured means
  } else {
    RunRobotTrials(gains, &out);
  }
  *state_.add_robot() = out;
}

std::uint64_t Sweep::NextTaskId() {
  const std::uint64_t id = state_.next_task_id();
  state_.set_next_task_id(id + 1);
  return id;
}

void Sweep::RunSimGate(const std::vector<double>& gains, pb::RobotStageResult* out) {
  const pb::JobConfig& c = state_.config();
  const double speed = out->speed();
  const pb::SimGate settings = SimGateSettings(c, speed, gains);
  const std::vector<pb::Scenario> scenarios = control::SimGateScenarios(settings);
  std::vector<pb::Task> tasks{RobotStageTask(c, NextTaskId(), speed, gains, nullptr, nullptr)};
  for (const pb::Scenario& sc : scenarios) {
    tasks.push_back(RobotStageTask(c, NextTaskId(), speed, gains, &sc, nullptr));
  }
  spdlog::info("robot stage, speed {:.3g}: sim-gate, {} standing-start episodes in simulation",
               speed, tasks.size());
  const std::vector<pb::Result> results = Evaluate(tasks);
  AppendRows(KindRows(speed, "gate", tasks, results));
  *out->mutable_sim_nominal() = results[0].episode();
  *out->mutable_gate_scenarios() = control::Summarize({results.begin() + 1, results.end()});
  *out->mutable_gate() =
      control::DecideSimGate(settings, out->sim_nominal(), out->gate_scenarios());
  spdlog::info("robot stage, speed {:.3g}: sim-gate {}: {}", speed,
               out->gate().passed() ? "passed" : "not passed", out->gate().evidence());
}

void Sweep::RunRobotTrials(const std::vector<double>& gains, pb::RobotStageResult* out) {
  const pb::JobConfig& c = state_.config();
  const double speed = out->speed();
  std::vector<pb::Task> tasks;
  for (int i = 0; i < c.robot_validation().trials(); ++i) {
    tasks.push_back(RobotStageTask(c, NextTaskId(), speed, gains, nullptr, &out->gate()));
  }
  spdlog::info("robot stage, speed {:.3g}: {} trials on the robot", speed, tasks.size());
  // Every trial's trace, an aborted one's too, goes into the run directory as it arrives.
  std::vector<pb::Result> aborted;
  evaluator_->SetResultHook([&](const pb::Task& task, uint32_t attempt, pb::Result* r) {
    StoreTrialTrace(out_dir_, task, attempt, r);
    if (r->episode().aborted()) aborted.push_back(*r);
  });
  std::vector<pb::Result> results;
  try {
    results = Evaluate(tasks);
  } catch (...) {
    evaluator_->SetResultHook(nullptr);
    throw;
  }
  evaluator_->SetResultHook(nullptr);
  AppendRows(KindRows(speed, "robot", tasks, results));
  SummarizeTrials(results, out);
  for (pb::Result& r : aborted) *out->add_aborted_trials() = std::move(r);
  spdlog::info(
      "robot stage, speed {:.3g}: {}/{} trials walking; CoT robot {:.4g} vs sim {:.4g}, speed "
      "error robot {:+.3f} vs sim {:+.3f} m/s",
      speed, out->trials_walking(), out->trials_size(), out->robot_cot_mean(),
      out->sim_nominal().cot(), out->robot_speed_error_mean(), out->sim_nominal().speed_error());
}

void Sweep::WriteCheckpoint(bool now) {
  const auto t = std::chrono::steady_clock::now();
  // Three fsyncs each: at most once a checkpoint period, except when asked for one now.
  if (!now && t - last_checkpoint_ < checkpoint_period_) return;
  last_checkpoint_ = t;
  // The rows the checkpoint counts reach the disk before the checkpoint does.
  SyncFile(out_dir_ / kEvaluationsFile);
  WriteFileDurably(out_dir_ / kCheckpointFile, CheckpointBytes(state_));
}

void Sweep::WriteResults() const { WriteFileDurably(out_dir_ / kResultsFile, ResultsJson(state_)); }

}  // namespace ramone::coordinator

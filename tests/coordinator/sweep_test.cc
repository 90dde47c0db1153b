#include "coordinator/sweep.h"

#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include "control/gains.h"
#include "control/scenario.h"
#include "coordinator/checkpoint_store.h"
#include "coordinator/job_config.h"
#include "coordinator/local_evaluator.h"
#include "proto/results.pb.h"
#include "proto/textproto.h"
#include "spdlog/fmt/fmt.h"
#include "worker/analytic_backend.h"

namespace ramone::coordinator {
namespace {

namespace fs = std::filesystem;

pb::JobConfig Job() {
  return ResolveJobConfig(ParseJobConfig(R"pb(
                                           job_id: "test"
                                           seed: 3
                                           objective: OBJECTIVE_ROSENBROCK
                                           speeds: [ 0.4, 0.3, 0.5 ]
                                           search {
                                             initial: [ 0.5, 2.0, 0.3 ]
                                             lower: [ 0.01, 0.01, 0.01 ]
                                             upper: [ 10, 10, 10 ]
                                           }
                                           cmaes { sigma0: 0.5 }
                                           stop { max_evaluations: 400 target_cost: 1e-8 }
                                           speed_overrides {
                                             speed: 0.5
                                             stop { max_evaluations: 200 }
                                           }
                                         )pb",
                                         "test"),
                          {});
}

std::string Slurp(const fs::path& p) {
  std::string text;
  wire::ReadTextFile(p.string(), &text);
  return text;
}

// Passes batches on until `limit`, then throws as a killed process would stop.
class DyingEvaluator final : public Evaluator {
 public:
  DyingEvaluator(Evaluator* inner, int limit) : inner_(inner), limit_(limit) {}
  std::vector<pb::Result> EvaluateBatch(const std::vector<pb::Task>& tasks) override {
    if (batches_++ == limit_) throw std::runtime_error("killed");
    return inner_->EvaluateBatch(tasks);
  }

 private:
  Evaluator* inner_;
  int limit_;
  int batches_ = 0;
};

fs::path TempDir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("ramone_sweep_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}

// The checkpoint's bytes without the results' wall-clock times (the only non-reproducible fields).
std::string WithoutClocks(pb::SweepCheckpoint c) {
  for (auto& d : *c.mutable_done()) {
    d.mutable_best()->clear_wall_time();
    d.mutable_initial()->clear_wall_time();
  }
  return c.SerializeAsString();
}

LocalEvaluator::BackendFactory Analytic() {
  return [] { return std::make_unique<worker::AnalyticBackend>(); };
}

TEST(SweepTest, RunsEveryStageFromItsNeighbour) {
  const fs::path dir = TempDir("stages");
  LocalEvaluator eval(1, Analytic());
  const pb::SweepCheckpoint done = Sweep(Job(), dir, &eval).Run();
  ASSERT_EQ(done.done_size(), 3);
  EXPECT_EQ(done.stage(), 3);
  // 0.4 from search.initial, 0.3 from 0.4's best, 0.5 from 0.4's best (nearest; 0.3 is 0.2 away).
  EXPECT_EQ(done.done(0).start(0), 0.5);
  EXPECT_EQ(done.done(1).start(0), done.done(0).best_x(0));
  EXPECT_EQ(done.done(2).start(0), done.done(0).best_x(0));
  EXPECT_GE(done.done(2).evaluations(), 200);
  EXPECT_LT(done.done(2).evaluations(), 200 + 7);  // whole generations of lambda = 7
  EXPECT_EQ(done.done(2).stop_name(), "max_evaluations");
  for (const auto& d : done.done()) {
    EXPECT_FALSE(d.stop_name().empty());
    EXPECT_TRUE(d.has_initial());
    EXPECT_LE(d.best().cost(), d.initial().cost());
  }
  EXPECT_NE(done.done(0).seed(), done.done(1).seed());
  // The CSV has a header, one initial row per speed and every CMA-ES evaluation.
  const std::string csv = Slurp(dir / "evaluations.csv");
  long rows = std::count(csv.begin(), csv.end(), '\n');
  long evals = 0;
  for (const auto& d : done.done()) evals += d.evaluations();
  // 0.4's start is search.initial (one row); 0.3 and 0.5 add their start point.
  EXPECT_EQ(rows, 1 + 3 + 2 + evals);
  EXPECT_NE(csv.find(",start,-1,1,"), std::string::npos);
  const std::string json = Slurp(dir / "results.json");
  pb::ResultsFile results;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(json, &results).ok()) << json;
  ASSERT_EQ(results.speeds_size(), 3);
  for (const pb::SpeedResults& e : results.speeds()) {
    EXPECT_TRUE(e.has_speed() && e.has_gains() && e.has_cost() && e.has_evaluations() &&
                e.has_stop() && e.has_hand_tuned() && e.hand_tuned().has_cost())
        << json;
    // Analytic results: no episode figures.
    EXPECT_FALSE(e.has_cot() || e.has_mean_speed() || e.has_speed_error() || e.has_fell() ||
                 e.has_walking())
        << json;
  }
  for (const char* key :
       {"\"speed\"", "\"gains\"", "\"cost\"", "\"evaluations\"", "\"hand_tuned\""})
    EXPECT_NE(json.find(key), std::string::npos) << key;
  fs::remove_all(dir);
}

TEST(SweepTest, ResumeAndThreadCountGiveIdenticalFiles) {
  const fs::path ref = TempDir("ref");
  {
    LocalEvaluator eval(1, Analytic());
    Sweep(Job(), ref, &eval).Run();
  }
  // Killed at several points (mid-stage, right after a stage start), resumed with other thread
  // counts.
  for (int kill_at : {3, 40, 75}) {
    const fs::path dir = TempDir("resume" + std::to_string(kill_at));
    {
      LocalEvaluator eval(2, Analytic());
      DyingEvaluator dying(&eval, kill_at);
      Sweep sweep(Job(), dir, &dying);
      EXPECT_THROW(sweep.Run(), std::runtime_error);
    }
    // A partial row after the checkpoint, as a crash mid-write would leave.
    std::ofstream(dir / "evaluations.csv", std::ios::app) << "0.3,cma,99,0,123,garbage";
    LocalEvaluator eval(3, Analytic());
    Sweep(Sweep::LoadCheckpoint(dir), dir, &eval).Run();
    EXPECT_EQ(Slurp(dir / "evaluations.csv"), Slurp(ref / "evaluations.csv")) << kill_at;
    EXPECT_EQ(Slurp(dir / "results.json"), Slurp(ref / "results.json")) << kill_at;
    EXPECT_EQ(WithoutClocks(Sweep::LoadCheckpoint(dir)), WithoutClocks(Sweep::LoadCheckpoint(ref)))
        << kill_at;
    fs::remove_all(dir);
  }
  fs::remove_all(ref);
}

// A stand-in for episode workers: a candidate "walks" a scenario when its first gain is within
// a band that narrows with the scenario's friction; cost from the distance to 1 plus the push.
class FakeEpisodes final : public Evaluator {
 public:
  std::vector<pb::Result> EvaluateBatch(const std::vector<pb::Task>& tasks) override {
    batches.push_back(tasks);
    std::vector<pb::Result> out;
    for (const auto& t : tasks) {
      pb::Result r;
      r.set_task_id(t.task_id());
      const double friction = t.has_scenario() ? t.scenario().friction() : 1.0;
      const auto at = optimum.find(t.speed());
      const double d = std::abs(std::log(t.x(0) / (at == optimum.end() ? 1.0 : at->second)));
      const bool walks =
          d < 0.5 * friction && !(standing_falls && t.episode().start() == pb::START_STANDING);
      pb::EpisodeResult* e = r.mutable_episode();
      e->set_walking(walks);
      e->set_fell(!walks);
      e->set_steps(walks ? 10 : 2);
      e->set_cot(0.2 + d);
      e->set_speed_error(0.01 * d);
      e->set_scuffs(walks ? 0 : 1);
      e->set_cost(walks ? 30 * (0.2 + d) + std::abs(t.scenario().push_force())
                        : 150 + (flat_falls ? 0.0 : d));
      e->set_fall_time(t.episode().duration_s());
      r.set_cost(e->cost());
      out.push_back(r);
    }
    return out;
  }
  std::vector<std::vector<pb::Task>> batches;
  std::map<double, double> optimum;  // speed -> the best x(0) there (1 where not listed)
  bool flat_falls = false;           // every fall costs the same: a plateau
  bool standing_falls = false;       // every episode from standing falls
};

pb::JobConfig RobustJob() {
  return ResolveJobConfig(
      ParseJobConfig(R"pb(
                       job_id: "robust"
                       seed: 5
                       speeds: [ 0.4, 0.5 ]
                       search { initial: [ 0.5, 0.3, 100, 100 ] }
                       cmaes { sigma0: 0.5 lambda: 6 }
                       stop { max_evaluations: 18 }
                       episode { duration_s: 2 }
                       robustness { scenarios: 4 validation_scenarios: 10 validation_duration_s: 3 }
                     )pb",
                     "robust"),
      {});
}

TEST(SweepTest, RobustGenerationsAreLambdaTimesMTasksOnSharedScenarios) {
  const fs::path dir = TempDir("robust");
  FakeEpisodes eval;
  const pb::JobConfig job = RobustJob();
  EXPECT_TRUE(job.cmaes().active());  // episode jobs default to active CMA
  const pb::SweepCheckpoint done = Sweep(job, dir, &eval).Run();
  ASSERT_EQ(done.done_size(), 2);
  // Per stage: the start batch (at the first speed only the hand-tuned point: 1 x 4), 3
  // generations of 6 x 4, the
  // validation batch (2 x 10 + 2 long + 2 job-length + 8 sensitivity).
  ASSERT_EQ(eval.batches.size(), 2u * (1 + 3 + 1));
  EXPECT_EQ(eval.batches[0].size(), 1u * 4);
  EXPECT_EQ(eval.batches[5].size(), 2u * 4);  // the second speed: hand-tuned and start
  for (int g = 1; g <= 3; ++g) {
    const auto& b = eval.batches[g];
    // From the second generation on, the incumbent best is evaluated again on the new set.
    ASSERT_EQ(b.size(), 6u * 4 + (g > 1 ? 4 : 0));
    for (std::size_t i = 0; i < b.size(); ++i) {
      // Candidate-major; every candidate meets the same four scenarios.
      EXPECT_EQ(b[i].scenario().index(), i % 4);
      EXPECT_EQ(b[i].scenario().SerializeAsString(), b[i % 4].scenario().SerializeAsString());
    }
    // Fresh scenarios each generation.
    EXPECT_NE(b[0].scenario().SerializeAsString(),
              eval.batches[g == 1 ? 2 : 1][0].scenario().SerializeAsString());
  }
  // Generation 0's set is the one the start points met.
  EXPECT_EQ(eval.batches[0][0].scenario().SerializeAsString(),
            eval.batches[1][0].scenario().SerializeAsString());
  const auto& val = eval.batches[4];
  ASSERT_EQ(val.size(), 2u * 10 + 2 + 2 + 8);
  EXPECT_EQ(val[0].scenario().SerializeAsString(), val[10].scenario().SerializeAsString());
  EXPECT_EQ(val[20].episode().duration_s(), 3.0);  // the long nominal episode
  EXPECT_FALSE(val[20].has_scenario());
  EXPECT_EQ(val[22].episode().duration_s(), 2.0);        // the job's episode
  EXPECT_NEAR(val[24].x(0), 0.95 * val[0].x(0), 1e-12);  // sensitivity: k_fc x 0.95
  for (const auto& t : val) {
    if (t.has_scenario()) {
      EXPECT_NE(t.scenario().SerializeAsString(),
                eval.batches[1][0].scenario().SerializeAsString());
    }
  }
  for (const auto& d : done.done()) {
    ASSERT_TRUE(d.has_validation());
    EXPECT_EQ(d.validation().scenarios(), 10);
    EXPECT_EQ(d.validation().best().scenarios(), 10);
    EXPECT_EQ(d.validation().hand().scenarios(), 10);
    EXPECT_EQ(d.validation().sensitivity_size(), 8);
    EXPECT_EQ(d.best_training().scenarios(), 4);
    EXPECT_EQ(d.evaluations(), 18);
    // The best: the highest walking fraction among everything evaluated, then the cost.
    EXPECT_GE(d.best_training().walking(), d.initial_training().walking());
  }
  const std::string json = Slurp(dir / "results.json");
  for (const char* key :
       {"\"robust\"", "\"validation\"", "\"hand_validation\"", "\"walking_fraction\"",
        "\"cot_p90\"", "\"sensitivity\"", "\"nominal\"", "\"scuffs\"", "\"abs_speed_error_p90\""}) {
    EXPECT_NE(json.find(key), std::string::npos) << key;
  }
  const std::string csv = Slurp(dir / "evaluations.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 4 + 72 + 8 + 32 + 8 + 72 + 8 + 32);
  fs::remove_all(dir);
}

// evaluations.csv's rows of the cma candidates, by candidate (speed/generation/index).
struct CandidateRows {
  std::vector<std::string> header;
  std::map<std::string, std::vector<std::vector<std::string>>> candidates;
  std::size_t column(const std::string& name) const {
    return static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  }
};

CandidateRows ReadCandidateRows(const fs::path& dir) {
  CandidateRows out;
  std::istringstream csv(Slurp(dir / "evaluations.csv"));
  std::string line;
  std::getline(csv, line);
  for (std::stringstream h(line); std::getline(h, line, ',');) out.header.push_back(line);
  while (std::getline(csv, line)) {
    std::vector<std::string> f;
    for (std::stringstream r(line); std::getline(r, line, ',');) f.push_back(line);
    if (f[1] == "cma") out.candidates[f[0] + "/" + f[2] + "/" + f[3]].push_back(f);
  }
  return out;
}

// robustness.not_walking_penalty: what CMA-ES is told for a candidate is its mean cost plus the
// penalty times its share of scenarios that do not walk; the reported cost is the mean alone.
TEST(SweepTest, NotWalkingPenaltyIsAddedToTheToldCostPerScenario) {
  const fs::path dir = TempDir("robust_penalty");
  FakeEpisodes eval;
  pb::JobConfig job = RobustJob();
  job.mutable_robustness()->set_not_walking_penalty(40);
  Sweep(job, dir, &eval).Run();
  const CandidateRows rows_of = ReadCandidateRows(dir);
  const auto& candidates = rows_of.candidates;
  const std::size_t cost = rows_of.column("cost"), told = rows_of.column("told_cost"),
                    walk = rows_of.column("walking");
  ASSERT_LT(walk, rows_of.header.size());
  ASSERT_FALSE(candidates.empty());
  int penalised = 0;
  for (const auto& [key, rows] : candidates) {
    SCOPED_TRACE(key);
    ASSERT_EQ(rows.size(), 4u);
    double mean = 0;
    int walking = 0;
    for (const auto& f : rows) {
      mean += std::stod(f[cost]) / 4;
      walking += f[walk] == "1" ? 1 : 0;
      EXPECT_EQ(f[told], rows[0][told]);  // one told cost per candidate
    }
    EXPECT_NEAR(std::stod(rows[0][told]), mean + 40.0 * (4 - walking) / 4, 1e-9);
    if (walking < 4) ++penalised;
  }
  EXPECT_GT(penalised, 0);  // the case is exercised
  fs::remove_all(dir);
}

// robustness.train_from_standing: each set (candidates', the incumbent's, the start's) is the
// scenarios plus the nominal episode from standing, which counts in the told mean and penalty.
TEST(SweepTest, TrainFromStandingAddsTheStandingEpisodeToEverySet) {
  const fs::path dir = TempDir("robust_standing");
  FakeEpisodes eval;
  eval.standing_falls = true;
  pb::JobConfig job = RobustJob();
  job.mutable_robustness()->set_not_walking_penalty(40);
  job.mutable_robustness()->set_train_from_standing(true);
  Sweep(job, dir, &eval).Run();
  int standing = 0;
  for (const auto& batch : eval.batches) {
    int in_sets = 0, from_standing = 0, nominal = 0;
    for (const auto& t : batch) {
      if (t.has_scenario()) {
        ++in_sets;
      } else if (t.episode().start() == pb::START_STANDING) {
        ++from_standing;
      } else {
        ++nominal;
      }
    }
    if (nominal > 0) continue;  // the validation's batch (held-out set, nominal episodes)
    EXPECT_EQ(in_sets, 4 * from_standing) << "a set is the 4 scenarios and one from standing";
    standing += from_standing;
  }
  EXPECT_GT(standing, 0);
  const CandidateRows rows_of = ReadCandidateRows(dir);
  const auto& candidates = rows_of.candidates;
  const std::size_t cost = rows_of.column("cost"), told = rows_of.column("told_cost"),
                    walk = rows_of.column("walking");
  ASSERT_FALSE(candidates.empty());
  for (const auto& [key, rows] : candidates) {
    SCOPED_TRACE(key);
    ASSERT_EQ(rows.size(), 5u);
    double mean = 0;
    int walking = 0;
    for (const auto& f : rows) {
      mean += std::stod(f[cost]) / 5;
      walking += f[walk] == "1" ? 1 : 0;
    }
    EXPECT_LE(walking, 4);  // the standing episode falls here
    EXPECT_NEAR(std::stod(rows[0][told]), mean + 40.0 * (5 - walking) / 5, 1e-9);
  }
  fs::remove_all(dir);
}

TEST(SweepTest, StageStartBetterTakesSearchInitialOnlyWhereItIsBetter) {
  // At 0.5 m/s the optimum is search.initial's k_fc (0.5), at 0.4 m/s k_fc = 0.05: the 0.4 best
  // does not walk at 0.5, the hand-tuned point does. Robust and nominal stages alike.
  for (const bool robust : {true, false}) {
    for (const auto start : {pb::STAGE_START_NEIGHBOUR, pb::STAGE_START_BETTER}) {
      SCOPED_TRACE(std::string(robust ? "robust " : "nominal ") + pb::StageStart_Name(start));
      const fs::path dir = TempDir("stage_start");
      FakeEpisodes eval;
      eval.optimum[0.4] = 0.05;
      eval.optimum[0.5] = 0.5;
      pb::JobConfig job = RobustJob();
      if (!robust) job.clear_robustness();
      job.set_stage_start(start);
      job.mutable_stop()->set_max_evaluations(60);
      const pb::SweepCheckpoint done = Sweep(ResolveJobConfig(job, {}), dir, &eval).Run();
      ASSERT_EQ(done.done_size(), 2);
      const auto& first = done.done(0);
      const auto& second = done.done(1);
      EXPECT_LT(first.best_x(0), 0.15);  // 0.4 m/s went towards its optimum at 0.05
      if (start == pb::STAGE_START_BETTER) {
        EXPECT_EQ(second.start(0), 0.5);  // search.initial
      } else {
        EXPECT_EQ(second.start(0), first.best_x(0));
      }
      // The second stage's first generation is drawn around its start (log-normal, the search
      // space's transform): its mean ln k_fc is nearer to that start's than to the other's.
      std::size_t at = 0;  // the second stage's start batch, then its first generation
      while (at < eval.batches.size() && eval.batches[at][0].speed() != 0.5) ++at;
      ASSERT_LT(at + 1, eval.batches.size());
      const auto& gen0 = eval.batches[at + 1];
      double mean = 0.0;
      for (const auto& t : gen0) mean += std::log(t.x(0)) / static_cast<double>(gen0.size());
      const double other = start == pb::STAGE_START_BETTER ? first.best_x(0) : 0.5;
      EXPECT_LT(std::abs(mean - std::log(second.start(0))), std::abs(mean - std::log(other)))
          << mean;
      if (!robust && start == pb::STAGE_START_BETTER) {
        EXPECT_LE(second.best().cost(), second.initial().cost());  // never worse than its start
      }
      fs::remove_all(dir);
    }
  }
}

TEST(SweepTest, StageStartBetterNeedsTheInitialEvaluation) {
  pb::JobConfig job = RobustJob();
  job.set_stage_start(pb::STAGE_START_BETTER);
  job.set_evaluate_initial(false);
  try {
    ResolveJobConfig(job, {});
    FAIL() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("stage_start"), std::string::npos) << e.what();
  }
  EXPECT_EQ(RobustJob().stage_start(), pb::STAGE_START_NEIGHBOUR);  // the resolved default
}

TEST(SweepTest, RobustResumeGivesIdenticalFiles) {
  const fs::path ref = TempDir("robust_ref");
  {
    FakeEpisodes eval;
    Sweep(RobustJob(), ref, &eval).Run();
  }
  for (int kill_at : {1, 4, 6}) {  // mid-stage, at the validation, right after a stage start
    const fs::path dir = TempDir("robust_resume" + std::to_string(kill_at));
    {
      FakeEpisodes eval;
      DyingEvaluator dying(&eval, kill_at);
      Sweep sweep(RobustJob(), dir, &dying);
      EXPECT_THROW(sweep.Run(), std::runtime_error);
    }
    FakeEpisodes eval;
    Sweep(Sweep::LoadCheckpoint(dir), dir, &eval).Run();
    EXPECT_EQ(Slurp(dir / "evaluations.csv"), Slurp(ref / "evaluations.csv")) << kill_at;
    EXPECT_EQ(Slurp(dir / "results.json"), Slurp(ref / "results.json")) << kill_at;
    fs::remove_all(dir);
  }
  fs::remove_all(ref);
}

TEST(SweepTest, ResumeNeedsTheCheckpointAndTheCsv) {
  const fs::path dir = TempDir("missing");
  EXPECT_THROW(Sweep::LoadCheckpoint(dir), ConfigError);
  fs::create_directories(dir);
  pb::SweepCheckpoint c;
  c.set_csv_bytes(100);
  LocalEvaluator eval(1, Analytic());
  EXPECT_THROW(Sweep(c, dir, &eval), std::runtime_error);
  fs::remove_all(dir);
}

// Every evaluation fails, as a worker whose backend cannot run the task would answer.
class FailingEvaluator final : public Evaluator {
 public:
  std::vector<pb::Result> EvaluateBatch(const std::vector<pb::Task>& tasks) override {
    std::vector<pb::Result> out(tasks.size());
    for (size_t i = 0; i < tasks.size(); ++i) {
      out[i].set_task_id(tasks[i].task_id());
      out[i].set_cost(std::numeric_limits<double>::infinity());
      out[i].set_error("backend threw: bad episode");
    }
    return out;
  }
};

TEST(SweepTest, AStageWhoseEveryEvaluationFailsEndsTheRunWithoutResults) {
  const fs::path dir = TempDir("errors");
  FailingEvaluator eval;
  try {
    Sweep(Job(), dir, &eval).Run();
    FAIL() << "a run of errors finished";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("every evaluation"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("bad episode"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir / "results.json"));
  fs::remove_all(dir);
}

// Raises the stop flag after `after` batches, as the coordinator's signal thread does.
class SignallingEvaluator final : public Evaluator {
 public:
  SignallingEvaluator(Evaluator* inner, std::atomic<int>* flag, int after)
      : inner_(inner), flag_(flag), after_(after) {}
  std::vector<pb::Result> EvaluateBatch(const std::vector<pb::Task>& tasks) override {
    if (++batches_ == after_) *flag_ = 15;
    return inner_->EvaluateBatch(tasks);
  }

 private:
  Evaluator* inner_;
  std::atomic<int>* flag_;
  int after_;
  int batches_ = 0;
};

TEST(SweepTest, AStopFlagEndsAtACheckpointThatResumesToTheSameFiles) {
  const fs::path ref = TempDir("stop_ref"), dir = TempDir("stop");
  {
    LocalEvaluator eval(1, Analytic());
    Sweep(Job(), ref, &eval).Run();
  }
  {
    std::atomic<int> flag{0};
    LocalEvaluator eval(1, Analytic());
    SignallingEvaluator signalling(&eval, &flag, 30);
    Sweep sweep(Job(), dir, &signalling);
    sweep.SetStopFlag(&flag);
    try {
      sweep.Run();
      FAIL() << "not interrupted";
    } catch (const Interrupted& e) {
      EXPECT_EQ(e.signal(), 15);
    }
    // The batch that saw the flag was finished and is in the checkpoint.
    const pb::SweepCheckpoint c = Sweep::LoadCheckpoint(dir);
    const std::string csv = Slurp(dir / "evaluations.csv");
    EXPECT_EQ(c.next_task_id() - 1,
              static_cast<uint64_t>(std::count(csv.begin(), csv.end(), '\n') - 1));
    EXPECT_EQ(c.csv_bytes(), csv.size());
    EXPECT_EQ(sweep.evaluations(), 29 * 7);  // 30 batches: the start point and 29 generations
    EXPECT_GT(sweep.budget(), sweep.evaluations());
  }
  LocalEvaluator eval(1, Analytic());
  Sweep(Sweep::LoadCheckpoint(dir), dir, &eval).Run();
  EXPECT_EQ(Slurp(dir / "evaluations.csv"), Slurp(ref / "evaluations.csv"));
  EXPECT_EQ(Slurp(dir / "results.json"), Slurp(ref / "results.json"));
  fs::remove_all(dir);
  fs::remove_all(ref);
}

// A stop asked for during a robust stage's last generation ends the run before the stage's
// validation batch (not after it), and the resumed run starts at the validation and writes the
// files of an uninterrupted run.
TEST(SweepTest, AStopFlagInTheLastGenerationComesBeforeTheValidation) {
  const fs::path ref = TempDir("stop_validation_ref"), dir = TempDir("stop_validation");
  {
    FakeEpisodes eval;
    Sweep(RobustJob(), ref, &eval).Run();
  }
  {
    std::atomic<int> flag{0};
    FakeEpisodes eval;
    SignallingEvaluator signalling(&eval, &flag, 4);  // start batch, then generations 1-3
    Sweep sweep(RobustJob(), dir, &signalling);
    sweep.SetStopFlag(&flag);
    EXPECT_THROW(sweep.Run(), Interrupted);
    ASSERT_EQ(eval.batches.size(), 4u);  // the validation batch was not sent
    const pb::SweepCheckpoint c = Sweep::LoadCheckpoint(dir);
    EXPECT_EQ(c.done_size(), 0);
    EXPECT_FALSE(c.current().stop_name().empty());
  }
  FakeEpisodes eval;
  Sweep(Sweep::LoadCheckpoint(dir), dir, &eval).Run();
  // Resumed: the first stage's validation, then the whole second stage.
  ASSERT_GE(eval.batches.size(), 1u);
  EXPECT_EQ(eval.batches[0].size(), 2u * 10 + 2 + 2 + 8);
  EXPECT_EQ(Slurp(dir / "evaluations.csv"), Slurp(ref / "evaluations.csv"));
  EXPECT_EQ(Slurp(dir / "results.json"), Slurp(ref / "results.json"));
  fs::remove_all(dir);
  fs::remove_all(ref);
}

// Every file of a directory, by name.
std::map<std::string, std::string> Snapshot(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::directory_iterator(dir)) files[e.path().filename()] = Slurp(e.path());
  return files;
}

// A run killed in its second stage: a real mid-run checkpoint.
fs::path KilledRun(const std::string& name, const pb::JobConfig& job, int kill_at) {
  const fs::path dir = TempDir(name);
  LocalEvaluator eval(1, Analytic());
  DyingEvaluator dying(&eval, kill_at);
  Sweep sweep(job, dir, &dying);
  sweep.SetCheckpointPeriod(std::chrono::milliseconds(0));
  EXPECT_THROW(sweep.Run(), std::runtime_error);
  return dir;
}

// Writes `bytes` as the checkpoint and asserts that loading it is refused and that nothing in the
// directory changed. Returns the number of cases (1).
int ExpectRefused(const fs::path& dir, const std::string& bytes, const std::string& what) {
  std::ofstream(dir / "checkpoint.pb", std::ios::binary | std::ios::trunc) << bytes;
  const auto before = Snapshot(dir);
  try {
    Sweep::LoadCheckpoint(dir);
    ADD_FAILURE() << "accepted: " << what;
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("--resume"), std::string::npos) << e.what();
  }
  EXPECT_EQ(Snapshot(dir), before) << what;
  return 1;
}

// Job() with a short first stage (three generations), so that a run reaches its second stage soon.
pb::JobConfig ShortFirstStage(std::uint64_t seed) {
  pb::JobConfig job = Job();
  job.set_seed(seed);
  pb::SpeedOverride* o = job.add_speed_overrides();
  o->set_speed(0.4);
  o->mutable_stop()->set_max_evaluations(21);
  return ResolveJobConfig(job, {});
}

TEST(SweepTest, DamagedCheckpointsAreRefusedAndChangeNothing) {
  const fs::path dir = KilledRun("damage", ShortFirstStage(3), 7);
  const std::string good = Slurp(dir / "checkpoint.pb");
  ASSERT_GT(good.size(), 100u);
  const pb::SweepCheckpoint state = Sweep::LoadCheckpoint(dir);
  ASSERT_EQ(state.stage(), 1);
  ASSERT_GT(state.cmaes().generation(), 0);
  int cases = 0;

  // Every truncation, an empty file included, and bytes appended.
  for (std::size_t n = 0; n < good.size(); ++n) {
    cases += ExpectRefused(dir, good.substr(0, n), "cut at " + std::to_string(n));
  }
  cases += ExpectRefused(dir, good + std::string(1, '\0'), "one byte appended");
  cases += ExpectRefused(dir, good + good, "written twice");
  // Every byte flipped (one bit, then all bits).
  for (std::size_t i = 0; i < good.size(); ++i) {
    for (unsigned char mask : {0x01, 0xff}) {
      std::string bad = good;
      bad[i] = static_cast<char>(bad[i] ^ mask);
      cases += ExpectRefused(dir, bad, "byte " + std::to_string(i) + " ^ " + std::to_string(mask));
    }
  }
  // Another run's checkpoint (other seed), written whole and valid on its own.
  const fs::path other = KilledRun("damage_other", ShortFirstStage(4), 7);
  cases += ExpectRefused(dir, Slurp(other / "checkpoint.pb"), "another run's checkpoint");
  fs::remove_all(other);
  // An old-format checkpoint (the bare message).
  cases += ExpectRefused(dir, state.SerializeAsString(), "no integrity header");

  // Whole and checksummed, but inconsistent with the run.
  const auto variant = [&](const std::string& what, auto edit) {
    pb::SweepCheckpoint c = state;
    edit(&c);
    cases += ExpectRefused(dir, CheckpointBytes(c), what);
  };
  variant("stage past the end", [](pb::SweepCheckpoint* c) { c->set_stage(4); });
  variant("stage negative", [](pb::SweepCheckpoint* c) { c->set_stage(-1); });
  variant("stage 0 with a done stage", [](pb::SweepCheckpoint* c) { c->set_stage(0); });
  variant("csv_bytes 0", [](pb::SweepCheckpoint* c) { c->set_csv_bytes(0); });
  variant("csv_bytes in the header", [](pb::SweepCheckpoint* c) { c->set_csv_bytes(10); });
  variant("csv_bytes mid-row",
          [](pb::SweepCheckpoint* c) { c->set_csv_bytes(c->csv_bytes() - 3); });
  variant("csv_bytes past the file",
          [](pb::SweepCheckpoint* c) { c->set_csv_bytes(c->csv_bytes() + 1000000); });
  variant("next_task_id ahead",
          [](pb::SweepCheckpoint* c) { c->set_next_task_id(c->next_task_id() + 1); });
  variant("next_task_id behind",
          [](pb::SweepCheckpoint* c) { c->set_next_task_id(c->next_task_id() - 1); });
  variant("next_task_id 0", [](pb::SweepCheckpoint* c) { c->set_next_task_id(0); });
  variant("generation ahead", [](pb::SweepCheckpoint* c) {
    c->mutable_cmaes()->set_generation(c->cmaes().generation() + 1);
  });
  variant("generation negative",
          [](pb::SweepCheckpoint* c) { c->mutable_cmaes()->set_generation(-1); });
  variant("CMA-ES of another dimension",
          [](pb::SweepCheckpoint* c) { c->mutable_cmaes()->set_dim(2); });
  variant("CMA-ES mean cut",
          [](pb::SweepCheckpoint* c) { c->mutable_cmaes()->mutable_mean()->RemoveLast(); });
  variant("running stage of another speed",
          [](pb::SweepCheckpoint* c) { c->mutable_current()->set_speed(0.5); });
  variant("job id", [](pb::SweepCheckpoint* c) { c->mutable_config()->set_job_id("other"); });
  variant("seed", [](pb::SweepCheckpoint* c) { c->mutable_config()->set_seed(99); });
  variant("unresolved config", [](pb::SweepCheckpoint* c) { c->mutable_config()->clear_stop(); });
  variant("no config", [](pb::SweepCheckpoint* c) { c->clear_config(); });
  variant("done stage of another speed",
          [](pb::SweepCheckpoint* c) { c->mutable_done(0)->set_speed(0.3); });

  // The run's other files damaged under a good checkpoint.
  const std::string config = Slurp(dir / "config.textproto");
  const std::string csv = Slurp(dir / "evaluations.csv");
  std::ofstream(dir / "config.textproto", std::ios::trunc) << "seed: 99\n" << config;
  cases += ExpectRefused(dir, good, "config.textproto edited");
  fs::remove(dir / "config.textproto");
  cases += ExpectRefused(dir, good, "config.textproto missing");
  std::ofstream(dir / "config.textproto", std::ios::trunc) << config;
  std::ofstream(dir / "evaluations.csv", std::ios::binary | std::ios::trunc)
      << csv.substr(0, state.csv_bytes() - 1);
  cases += ExpectRefused(dir, good, "evaluations.csv shorter than csv_bytes");
  // Row 7's task id (the sixth column, after the scenario) made 8.
  std::string swapped = csv;
  std::size_t row = 0;
  for (int i = 0; i < 7; ++i) row = swapped.find('\n', row) + 1;
  std::size_t col = row;
  for (int i = 0; i < 5; ++i) col = swapped.find(',', col) + 1;
  ASSERT_EQ(swapped.substr(col, 2), "7,");
  swapped[col] = '8';
  std::ofstream(dir / "evaluations.csv", std::ios::binary | std::ios::trunc) << swapped;
  cases += ExpectRefused(dir, good, "a row's task id");
  fs::remove(dir / "evaluations.csv");
  cases += ExpectRefused(dir, good, "evaluations.csv missing");

  // Restored, it loads and resumes to the uninterrupted run's files.
  std::ofstream(dir / "evaluations.csv", std::ios::binary | std::ios::trunc) << csv;
  std::ofstream(dir / "checkpoint.pb", std::ios::binary | std::ios::trunc) << good;
  const fs::path ref = TempDir("damage_ref");
  {
    LocalEvaluator eval(1, Analytic());
    Sweep(ShortFirstStage(3), ref, &eval).Run();
  }
  LocalEvaluator eval(1, Analytic());
  Sweep(Sweep::LoadCheckpoint(dir), dir, &eval).Run();
  EXPECT_EQ(Slurp(dir / "results.json"), Slurp(ref / "results.json"));
  EXPECT_EQ(Slurp(dir / "evaluations.csv"), Slurp(ref / "evaluations.csv"));
  std::printf("%d damaged checkpoints refused (checkpoint of %zu bytes)\n", cases, good.size());
  fs::remove_all(dir);
  fs::remove_all(ref);
}

}  // namespace
}  // namespace ramone::coordinator

namespace ramone::coordinator {
namespace {

// The robot stage: after the sweep, each speed's best is screened from standing in simulation
// (the gate batch, no sim-gate record), and only a speed whose gate passed gets robot trials,
// each carrying the passed gate for exactly its speed and gains. Here every standing-start
// episode at 0.5 m/s falls, so 0.5 m/s never reaches the robot.
class GateFailsAtHalf final : public Evaluator {
 public:
  std::vector<pb::Result> EvaluateBatch(const std::vector<pb::Task>& tasks) override {
    std::vector<pb::Result> out = inner.EvaluateBatch(tasks);
    for (std::size_t i = 0; i < tasks.size(); ++i) {
      if (tasks[i].episode().start() == pb::START_STANDING && tasks[i].speed() == 0.5) {
        out[i].mutable_episode()->set_walking(false);
        out[i].mutable_episode()->set_fell(true);
      }
    }
    return out;
  }
  FakeEpisodes inner;
};

TEST(SweepTest, OnlyGainsThatPassedTheSimGateFromStandingReachTheRobot) {
  const fs::path dir = TempDir("robot-stage");
  pb::JobConfig job = RobustJob();
  job.mutable_robot_validation()->set_trials(2);
  job.mutable_robot_validation()->set_gate_scenarios(3);
  job = ResolveJobConfig(job, {});
  GateFailsAtHalf eval;
  Sweep sweep(job, dir, &eval);
  const pb::SweepCheckpoint done = sweep.Run();
  ASSERT_EQ(done.robot_size(), 2);
  int robot_batches = 0;
  for (const auto& batch : eval.inner.batches) {
    const bool robot =
        std::any_of(batch.begin(), batch.end(), [](const pb::Task& t) { return t.has_sim_gate(); });
    if (!robot) continue;
    ++robot_batches;
    ASSERT_EQ(batch.size(), 2u);
    for (const pb::Task& t : batch) {
      ASSERT_TRUE(t.has_sim_gate());
      EXPECT_TRUE(t.sim_gate().passed());
      EXPECT_EQ(t.sim_gate().start(), pb::START_STANDING);
      EXPECT_EQ(t.sim_gate().speed(), t.speed());
      EXPECT_NE(t.speed(), 0.5);
      ASSERT_EQ(t.sim_gate().gains_size(), t.x_size());
      for (int i = 0; i < t.x_size(); ++i) EXPECT_EQ(t.sim_gate().gains(i), t.x(i));
      EXPECT_EQ(t.episode().start(), pb::START_STANDING);
      EXPECT_DOUBLE_EQ(t.episode().control_period_s(), 0.001);
      EXPECT_FALSE(t.has_scenario());
    }
  }
  EXPECT_EQ(robot_batches, 1);
  for (const pb::RobotStageResult& r : done.robot()) {
    if (r.speed() == 0.5) {
      EXPECT_FALSE(r.gate().passed());
      EXPECT_FALSE(r.skipped().empty());
      EXPECT_EQ(r.trials_size(), 0);
      // No trial, no measured mean (results.json leaves them out rather than print 0).
      EXPECT_TRUE(std::isnan(r.robot_cot_mean()));
      EXPECT_TRUE(std::isnan(r.robot_speed_error_mean()));
    } else {
      EXPECT_TRUE(r.gate().passed()) << r.gate().evidence();
      EXPECT_EQ(r.gate_scenarios().scenarios(), 3);
      EXPECT_EQ(r.trials_size(), 2);
    }
  }
  const std::string json = Slurp(dir / "results.json");
  EXPECT_NE(json.find("\"robot\": ["), std::string::npos) << json;
  EXPECT_NE(json.find("\"sim_cot\""), std::string::npos);
  // The run's files still load as a finished checkpoint (rows and task ids consistent).
  EXPECT_NO_THROW(Sweep::LoadCheckpoint(dir));
  fs::remove_all(dir);
}

// Two speeds; at 0.7 m/s the stage starts from gains that fall (k_fc = 0.01, far from the
// fake's optimum), so none of its first generations walks.
pb::JobConfig RestartJob(bool robust, bool restart) {
  pb::JobConfig job = ParseJobConfig(R"pb(
                                       job_id: "restart"
                                       seed: 7
                                       speeds: [ 0.4, 0.7 ]
                                       search { initial: [ 0.5, 0.3, 100, 100 ] }
                                       cmaes { sigma0: 0.3 lambda: 6 }
                                       stop { max_evaluations: 60 }
                                       episode { duration_s: 2 }
                                       speed_overrides {
                                         speed: 0.7
                                         start: [ 0.01, 0.3, 100, 100 ]
                                       }
                                     )pb",
                                     "restart");
  if (restart) {
    job.mutable_restart()->set_rule(pb::RESTART_IPOP);
    job.mutable_restart()->set_generations(2);
    job.mutable_restart()->set_max_restarts(2);
  }
  if (robust) {
    pb::RobustnessConfig* r = job.mutable_robustness();
    r->set_scenarios(3);
    r->set_validation_scenarios(4);
    r->set_validation_duration_s(3);
    r->set_sensitivity(false);
  }
  return ResolveJobConfig(job, {});
}

bool Walks(const pb::StageResult& d) {
  return d.has_validation() ? d.best_training().walking() > 0
                            : d.best().has_episode() && d.best().episode().walking();
}

TEST(SweepTest, RestartsAStageWhoseFirstGenerationsDoNotWalk) {
  // optimum at 0.7 m/s: search.initial's k_fc (0.5), then 0.6, which the 0.4 m/s stage's best
  // (optimum 0.6 there) is nearer to.
  for (const bool robust : {false, true}) {
    for (const double at07 : {0.5, 0.6}) {
      SCOPED_TRACE(fmt::format("{} optimum {}", robust ? "robust" : "nominal", at07));
      const fs::path dir = TempDir("restart");
      FakeEpisodes eval;
      eval.optimum[0.4] = 0.6;
      eval.optimum[0.7] = at07;
      const pb::SweepCheckpoint done = Sweep(RestartJob(robust, true), dir, &eval).Run();
      ASSERT_EQ(done.done_size(), 2);
      // 0.4 m/s walks from its start: no restart there.
      EXPECT_EQ(done.done(0).restarts_size(), 0);
      EXPECT_TRUE(Walks(done.done(0)));
      // 0.7 m/s: one restart after its first two generations, with twice the population, from
      // the better point; it walks, so no second one.
      const pb::StageResult& st = done.done(1);
      ASSERT_EQ(st.restarts_size(), 1);
      const pb::StageRestart& r = st.restarts(0);
      EXPECT_EQ(r.generation(), 2);
      EXPECT_EQ(r.evaluations(), 12);
      EXPECT_EQ(r.lambda(), 12);
      EXPECT_EQ(r.mu(), 6);
      EXPECT_EQ(r.origin(), at07 == 0.5 ? "search.initial" : "the best of 0.4 m/s");
      EXPECT_EQ(r.start(0), at07 == 0.5 ? 0.5 : done.done(0).best_x(0));
      EXPECT_GT(r.start_walking(), 0);
      EXPECT_NE(r.reason().find("first 2 generations"), std::string::npos) << r.reason();
      EXPECT_TRUE(Walks(st));
      EXPECT_EQ(st.evaluations(), 60);  // the stage's budget over both searches
      EXPECT_EQ(st.generations(), 2 + 4);
      EXPECT_EQ(st.stop_name(), "max_evaluations");
      EXPECT_NE(st.stop_reason().find("2 searches"), std::string::npos) << st.stop_reason();
      // The batches at 0.7: start, 2 of 6, the restart points (+ the incumbent), 4 of 12.
      const std::size_t m = robust ? 3 : 1;
      std::vector<std::size_t> sizes;
      std::size_t restart_batch = 0;
      for (std::size_t b = 0; b < eval.batches.size(); ++b) {
        if (eval.batches[b][0].speed() != 0.7 || eval.batches[b][0].episode().duration_s() != 2)
          continue;
        if (sizes.size() == 3) restart_batch = b;
        sizes.push_back(eval.batches[b].size());
      }
      // The restart points: search.initial and 0.4's best; under robust evaluation the
      // incumbent meets every generation's set but the restart's (measured in its batch).
      std::vector<std::size_t> expect{2 * m, 6 * m, 6 * m + (robust ? m : 0),
                                      2 * m + (robust ? m : 0)};
      for (std::size_t g = 0; g < 4; ++g) expect.push_back(12 * m + (robust && g > 0 ? m : 0));
      if (robust) expect.push_back(2 * 4 + 2 + 2);  // the validation
      EXPECT_EQ(sizes, expect);
      // The new search's first generation is drawn around the restart's start.
      double mean = 0.0;
      const auto& gen0 = eval.batches[restart_batch + 1];
      for (std::size_t i = 0; i < 12; ++i) mean += std::log(gen0[i * m].x(0)) / 12.0;
      EXPECT_LT(std::abs(mean - std::log(r.start(0))), 0.5) << mean;
      // Where it happened, in both files.
      const std::string csv = Slurp(dir / "evaluations.csv");
      EXPECT_NE(csv.find("0.69999999999999996,restart,2,0,"), std::string::npos);
      EXPECT_NE(csv.find("0.69999999999999996,restart,2,1,"), std::string::npos);
      EXPECT_NE(csv.find("0.69999999999999996,cma,5,"), std::string::npos);  // stage numbering
      const std::string json = Slurp(dir / "results.json");
      EXPECT_NE(json.find("\"restarts\""), std::string::npos) << json;
      EXPECT_NE(json.find("\"origin\": \"" + r.origin() + "\""), std::string::npos) << json;
      EXPECT_NO_THROW(Sweep::LoadCheckpoint(dir));
      fs::remove_all(dir);
    }
  }
}

TEST(SweepTest, WithoutTheRestartRuleTheStageKeepsFalling) {
  for (const bool robust : {false, true}) {
    const fs::path dir = TempDir("no_restart");
    FakeEpisodes eval;
    eval.optimum[0.4] = 0.6;
    eval.optimum[0.7] = 0.5;
    eval.flat_falls = true;
    const pb::JobConfig job = RestartJob(robust, false);
    EXPECT_FALSE(job.has_restart());
    const pb::SweepCheckpoint done = Sweep(job, dir, &eval).Run();
    for (const auto& d : done.done()) EXPECT_EQ(d.restarts_size(), 0);
    EXPECT_FALSE(Walks(done.done(1)));
    EXPECT_EQ(Slurp(dir / "evaluations.csv").find(",restart,"), std::string::npos);
    EXPECT_EQ(Slurp(dir / "results.json").find("\"restarts\""), std::string::npos);
    fs::remove_all(dir);
  }
}

TEST(SweepTest, RestartsGrowThePopulationUntilMaxRestartsWhileNothingWalks) {
  const fs::path dir = TempDir("restarts_max");
  FakeEpisodes eval;
  eval.optimum[0.4] = 0.6;
  eval.optimum[0.7] = 1e-3;  // below the box: nothing walks at 0.7 m/s
  const pb::SweepCheckpoint done = Sweep(RestartJob(false, true), dir, &eval).Run();
  const pb::StageResult& st = done.done(1);
  ASSERT_EQ(st.restarts_size(), 2);
  EXPECT_EQ(st.restarts(0).lambda(), 12);
  EXPECT_EQ(st.restarts(1).lambda(), 24);
  EXPECT_EQ(st.restarts(0).generation(), 2);
  EXPECT_EQ(st.restarts(1).generation(), 4);
  EXPECT_EQ(st.restarts(1).evaluations(), 12 + 24);
  EXPECT_EQ(st.restarts(0).start_walking(), 0);
  EXPECT_EQ(st.evaluations(), 60);
  EXPECT_FALSE(Walks(st));
  fs::remove_all(dir);
}

TEST(SweepTest, ARestartedStageResumesToIdenticalFiles) {
  for (const bool robust : {false, true}) {
    SCOPED_TRACE(robust ? "robust" : "nominal");
    const fs::path ref = TempDir("restart_ref");
    int batches = 0;
    {
      FakeEpisodes eval;
      eval.optimum[0.4] = 0.6;
      eval.optimum[0.7] = 0.6;
      Sweep(RestartJob(robust, true), ref, &eval).Run();
      batches = static_cast<int>(eval.batches.size());
    }
    // Killed at every batch: before, at and after the restart's own batch.
    for (int kill_at = 1; kill_at < batches; ++kill_at) {
      const fs::path dir = TempDir("restart_resume" + std::to_string(kill_at));
      {
        FakeEpisodes eval;
        eval.optimum[0.4] = 0.6;
        eval.optimum[0.7] = 0.6;
        DyingEvaluator dying(&eval, kill_at);
        Sweep sweep(RestartJob(robust, true), dir, &dying);
        sweep.SetCheckpointPeriod(std::chrono::milliseconds(0));
        EXPECT_THROW(sweep.Run(), std::runtime_error);
      }
      FakeEpisodes eval;
      eval.optimum[0.4] = 0.6;
      eval.optimum[0.7] = 0.6;
      Sweep(Sweep::LoadCheckpoint(dir), dir, &eval).Run();
      EXPECT_EQ(Slurp(dir / "evaluations.csv"), Slurp(ref / "evaluations.csv")) << kill_at;
      EXPECT_EQ(Slurp(dir / "results.json"), Slurp(ref / "results.json")) << kill_at;
      fs::remove_all(dir);
    }
    // A checkpoint whose restarts the config does not allow is refused.
    pb::SweepCheckpoint c;
    {
      const fs::path dir = TempDir("restart_refused");
      FakeEpisodes eval;
      eval.optimum[0.4] = 0.6;
      eval.optimum[0.7] = 0.6;
      DyingEvaluator dying(&eval, batches - 2);  // in the restarted search
      Sweep sweep(RestartJob(robust, true), dir, &dying);
      sweep.SetCheckpointPeriod(std::chrono::milliseconds(0));
      EXPECT_THROW(sweep.Run(), std::runtime_error);
      c = Sweep::LoadCheckpoint(dir);
      ASSERT_EQ(c.current().restarts_size(), 1);
      c.mutable_current()->mutable_restarts(0)->set_evaluations(13);
      ExpectRefused(dir, CheckpointBytes(c), "restart evaluations");
      fs::remove_all(dir);
    }
    fs::remove_all(ref);
  }
}

// RobustJob() with the final selection on: six generations a speed, 6 selection scenarios.
pb::JobConfig SelectionJob(int points) {
  pb::JobConfig job = RobustJob();
  job.mutable_stop()->set_max_evaluations(36);
  job.mutable_robustness()->set_selection_scenarios(6);
  job.mutable_robustness()->set_selection_points(points);
  return ResolveJobConfig(job, {});
}

// FakeEpisodes, except that in a final selection's batch (its tasks carry scenarios of the
// selection stream) every episode of the batch's last point falls: the stage's last best is then
// never the pick when there is another point to pick. Keeps every batch's results.
class LastPointFallsInTheSelection final : public Evaluator {
 public:
  explicit LastPointFallsInTheSelection(const pb::JobConfig& job) {
    for (double v : job.speeds()) {
      for (const pb::Scenario& sc : control::DrawScenarios(job.robustness(), job.seed(), v, 0,
                                                           job.robustness().selection_scenarios(),
                                                           control::ScenarioStream::kSelection)) {
        selection_.insert(sc.SerializeAsString());
      }
    }
  }
  bool InSelection(const pb::Task& t) const {
    return t.has_scenario() && selection_.count(t.scenario().SerializeAsString()) > 0;
  }
  std::vector<pb::Result> EvaluateBatch(const std::vector<pb::Task>& tasks) override {
    std::vector<pb::Result> out = inner.EvaluateBatch(tasks);
    for (std::size_t i = 0; i < tasks.size(); ++i) {
      if (!InSelection(tasks[i])) continue;
      if (!std::equal(tasks[i].x().begin(), tasks[i].x().end(), tasks.back().x().begin(),
                      tasks.back().x().end())) {
        continue;
      }
      pb::EpisodeResult* e = out[i].mutable_episode();
      e->set_walking(false);
      e->set_fell(true);
      e->set_cost(150);
      out[i].set_cost(150);
    }
    results.push_back(out);
    return out;
  }
  FakeEpisodes inner;
  std::vector<std::vector<pb::Result>> results;

 private:
  std::set<std::string> selection_;
};

bool SameX(const pb::Task& t, const google::protobuf::RepeatedField<double>& x) {
  return std::equal(t.x().begin(), t.x().end(), x.begin(), x.end());
}

// The selection's batch at each speed: every recorded best point on the same selection
// scenarios, and its pick the BetterSummary winner there (ties: the later point); the pick is
// what the validation ran, what results.json and the next speed's start carry.
TEST(SweepTest, TheFinalSelectionPicksTheBestOfTheStagesBestPointsOnItsOwnScenarios) {
  const fs::path dir = TempDir("selection");
  const pb::JobConfig job = SelectionJob(3);
  EXPECT_EQ(job.robustness().selection_points(), 3);
  LastPointFallsInTheSelection eval(job);
  const pb::SweepCheckpoint done = Sweep(job, dir, &eval).Run();
  ASSERT_EQ(done.done_size(), 2);
  const auto& batches = eval.inner.batches;
  int picked_earlier = 0;
  std::size_t selection_rows = 0;
  for (const pb::StageResult& d : done.done()) {
    SCOPED_TRACE(d.speed());
    const int n = d.best_points_size();
    ASSERT_GE(n, 1);
    ASSERT_LE(n, 3);
    ASSERT_TRUE(d.has_selection());
    // Exactly one batch of selection tasks at this speed: n points x 6 scenarios, point-major.
    std::size_t at = batches.size();
    for (std::size_t b = 0; b < batches.size(); ++b) {
      if (batches[b][0].speed() != d.speed() || !eval.InSelection(batches[b][0])) continue;
      EXPECT_EQ(at, batches.size()) << "a second selection batch";
      at = b;
    }
    ASSERT_LT(at + 1, batches.size());
    const auto& tasks = batches[at];
    ASSERT_EQ(tasks.size(), static_cast<std::size_t>(n) * 6);
    std::vector<pb::ScenarioSummary> summaries;
    for (int i = 0; i < n; ++i) {
      std::vector<pb::Result> part;
      for (int j = 0; j < 6; ++j) {
        const pb::Task& t = tasks[static_cast<std::size_t>(i * 6 + j)];
        EXPECT_TRUE(eval.InSelection(t));
        EXPECT_TRUE(SameX(t, d.best_points(i).x()));
        EXPECT_EQ(t.scenario().index(), static_cast<std::uint32_t>(j));
        EXPECT_EQ(t.scenario().SerializeAsString(),
                  tasks[static_cast<std::size_t>(j)].scenario().SerializeAsString());
        part.push_back(eval.results[at][static_cast<std::size_t>(i * 6 + j)]);
      }
      summaries.push_back(control::Summarize(part));
      EXPECT_EQ(d.best_points(i).selection().SerializeAsString(),
                summaries.back().SerializeAsString());
    }
    // The winner, by the order of stage bests; a later point wins ties.
    int pick = 0;
    for (int i = 1; i < n; ++i) {
      if (!control::BetterSummary(summaries[static_cast<std::size_t>(pick)],
                                  summaries[static_cast<std::size_t>(i)])) {
        pick = i;
      }
    }
    EXPECT_EQ(d.selection().pick(), pick);
    if (n > 1) {
      EXPECT_LT(pick, n - 1);  // the last point fell every selection episode
      ++picked_earlier;
    }
    EXPECT_EQ(d.selection().scenarios(), 6);
    EXPECT_EQ(d.selection().generation(), d.best_points(pick).generation());
    EXPECT_EQ(d.best_generation(), d.best_points(pick).generation());
    EXPECT_EQ(d.best_training().SerializeAsString(),
              d.best_points(pick).training().SerializeAsString());
    EXPECT_TRUE(std::equal(d.best_x().begin(), d.best_x().end(), d.best_points(pick).x().begin(),
                           d.best_points(pick).x().end()));
    // The next batch is the validation, of the pick.
    const auto& val = batches[at + 1];
    ASSERT_EQ(val.size(), 2u * 10 + 2 + 2 + 8);
    EXPECT_TRUE(SameX(val[0], d.best_x()));
    EXPECT_TRUE(SameX(val[20], d.best_x()));
    EXPECT_FALSE(eval.InSelection(val[0]));
    selection_rows += tasks.size();
  }
  EXPECT_GT(picked_earlier, 0) << "no stage had a point to pick over its last best";
  // The second speed starts from the first one's pick.
  EXPECT_TRUE(std::equal(done.done(1).start().begin(), done.done(1).start().end(),
                         done.done(0).best_x().begin(), done.done(0).best_x().end()));

  const std::string csv = Slurp(dir / "evaluations.csv");
  std::size_t rows = 0;
  for (std::size_t p = csv.find(",selection,"); p != std::string::npos;
       p = csv.find(",selection,", p + 1)) {
    ++rows;
  }
  EXPECT_EQ(rows, selection_rows);
  pb::ResultsFile results;
  const std::string json = Slurp(dir / "results.json");
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(json, &results).ok()) << json;
  ASSERT_EQ(results.speeds_size(), 2);
  for (int k = 0; k < 2; ++k) {
    const pb::StageResult& d = done.done(k);  // speeds 0.4 and 0.5: the same order
    const pb::SelectionResults& s = results.speeds(k).robust().selection();
    EXPECT_EQ(s.scenarios(), 6);
    EXPECT_EQ(s.pick(), d.selection().pick());
    EXPECT_EQ(s.generation(), d.best_generation());
    EXPECT_EQ(results.speeds(k).robust().best_generation(), d.best_generation());
    EXPECT_EQ(s.picked().walking(), d.best_points(s.pick()).selection().walking());
    ASSERT_EQ(s.candidates_size(), d.best_points_size());
    for (int i = 0; i < s.candidates_size(); ++i) {
      const pb::SelectionCandidateResults& c = s.candidates(i);
      EXPECT_EQ(c.generation(), d.best_points(i).generation());
      EXPECT_EQ(c.x_size(), 4);
      EXPECT_EQ(c.selection().scenarios(), 6);
      EXPECT_TRUE(c.selection().has_walking());
      EXPECT_TRUE(c.selection().has_cost_mean());
      EXPECT_TRUE(c.training().has_walking());
    }
    EXPECT_EQ(results.speeds(k).gains().struct_value().fields().at("k_fc").number_value(),
              d.best_x(0));
  }
  EXPECT_NO_THROW(Sweep::LoadCheckpoint(dir));
  fs::remove_all(dir);
}

// selection_points bounds the records to the most recent distinct best points: the stage's
// records with 2 kept are the last 2 of its records with all of them kept.
TEST(SweepTest, TheFinalSelectionKeepsTheLastSelectionPointsBestPoints) {
  std::vector<pb::SweepCheckpoint> runs;
  for (int points : {2, 256}) {
    const fs::path dir = TempDir("selection_points" + std::to_string(points));
    FakeEpisodes eval;
    runs.push_back(Sweep(SelectionJob(points), dir, &eval).Run());
    fs::remove_all(dir);
  }
  // The first stage is the same run up to its selection.
  const pb::StageResult& kept = runs[0].done(0);
  const pb::StageResult& all = runs[1].done(0);
  ASSERT_GT(all.best_points_size(), 2) << "the stage's best changed too rarely to test the bound";
  ASSERT_EQ(kept.best_points_size(), 2);
  std::set<std::vector<double>> distinct;
  for (int i = 0; i < all.best_points_size(); ++i) {
    distinct.insert({all.best_points(i).x().begin(), all.best_points(i).x().end()});
  }
  EXPECT_EQ(distinct.size(), static_cast<std::size_t>(all.best_points_size()));
  EXPECT_EQ(all.best_points(0).generation(), -1);  // the stage's start point
  for (int i = 0; i < 2; ++i) {
    pb::BestPoint a = kept.best_points(i), b = all.best_points(all.best_points_size() - 2 + i);
    a.clear_selection();
    b.clear_selection();
    EXPECT_EQ(a.SerializeAsString(), b.SerializeAsString()) << i;
  }
  // Generations in the order the points became best.
  for (int i = 1; i < all.best_points_size(); ++i) {
    EXPECT_LE(all.best_points(i - 1).generation(), all.best_points(i).generation());
  }
}

// Killed at every batch, the selection's among them, or stopped right after the selection, a
// run resumes to the files of an uninterrupted one; a checkpoint with more best points than the
// config keeps is refused.
TEST(SweepTest, ARunWithTheFinalSelectionResumesToIdenticalFiles) {
  const pb::JobConfig job = SelectionJob(3);
  const fs::path ref = TempDir("selection_ref");
  int batches = 0;
  int selection_batch = -1;
  {
    LastPointFallsInTheSelection eval(job);
    Sweep(job, ref, &eval).Run();
    batches = static_cast<int>(eval.inner.batches.size());
    for (int b = 0; b < batches && selection_batch < 0; ++b) {
      if (eval.InSelection(eval.inner.batches[static_cast<std::size_t>(b)][0])) selection_batch = b;
    }
  }
  ASSERT_GT(selection_batch, 0);
  for (int kill_at = 1; kill_at < batches; ++kill_at) {
    const fs::path dir = TempDir("selection_resume" + std::to_string(kill_at));
    {
      LastPointFallsInTheSelection eval(job);
      DyingEvaluator dying(&eval, kill_at);
      Sweep sweep(job, dir, &dying);
      sweep.SetCheckpointPeriod(std::chrono::milliseconds(0));
      EXPECT_THROW(sweep.Run(), std::runtime_error);
    }
    LastPointFallsInTheSelection eval(job);
    Sweep(Sweep::LoadCheckpoint(dir), dir, &eval).Run();
    EXPECT_EQ(Slurp(dir / "evaluations.csv"), Slurp(ref / "evaluations.csv")) << kill_at;
    EXPECT_EQ(Slurp(dir / "results.json"), Slurp(ref / "results.json")) << kill_at;
    fs::remove_all(dir);
  }
  // Stopped by the flag during the selection's batch: the checkpoint holds the pick, and the
  // resumed run starts with the validation.
  const fs::path dir = TempDir("selection_stop");
  {
    std::atomic<int> flag{0};
    LastPointFallsInTheSelection eval(job);
    SignallingEvaluator signalling(&eval, &flag, selection_batch + 1);
    Sweep sweep(job, dir, &signalling);
    sweep.SetStopFlag(&flag);
    EXPECT_THROW(sweep.Run(), Interrupted);
    const pb::SweepCheckpoint c = Sweep::LoadCheckpoint(dir);
    ASSERT_EQ(c.done_size(), 0);
    EXPECT_TRUE(c.current().has_selection());
    // More best points than the config keeps.
    pb::SweepCheckpoint bad = c;
    *bad.mutable_current()->add_best_points() = c.current().best_points(0);
    const std::string good = Slurp(dir / "checkpoint.pb");
    ExpectRefused(dir, CheckpointBytes(bad), "best points beyond selection_points");
    std::ofstream(dir / "checkpoint.pb", std::ios::binary | std::ios::trunc) << good;
  }
  LastPointFallsInTheSelection eval(job);
  Sweep(Sweep::LoadCheckpoint(dir), dir, &eval).Run();
  ASSERT_FALSE(eval.inner.batches.empty());
  EXPECT_EQ(eval.inner.batches[0].size(), 2u * 10 + 2 + 2 + 8);
  EXPECT_EQ(Slurp(dir / "evaluations.csv"), Slurp(ref / "evaluations.csv"));
  EXPECT_EQ(Slurp(dir / "results.json"), Slurp(ref / "results.json"));
  fs::remove_all(dir);
  fs::remove_all(ref);
}

// A co-design job's points are the gains and the design scales: the selection's tasks carry
// every coordinate and the co-design section, as the validation's do.
TEST(SweepTest, TheFinalSelectionRunsCodesignPointsWithTheirDesign) {
  pb::JobConfig job = ParseJobConfig(R"pb(
                                       job_id: "codesign"
                                       seed: 5
                                       speeds: [ 0.4 ]
                                       search { initial: [ 0.5, 0.3, 100, 100, 1.0, 1.0 ] }
                                       codesign { parameters: [ "step_length", "pitch" ] }
                                       cmaes { sigma0: 0.5 lambda: 6 }
                                       stop { max_evaluations: 30 }
                                       episode { duration_s: 2 }
                                       robustness {
                                         scenarios: 3
                                         validation_scenarios: 4
                                         validation_duration_s: 3
                                         selection_scenarios: 5
                                       }
                                     )pb",
                                     "codesign");
  job = ResolveJobConfig(job, {});
  EXPECT_EQ(job.robustness().selection_points(), 8);  // the default
  const fs::path dir = TempDir("selection_codesign");
  LastPointFallsInTheSelection eval(job);
  const pb::SweepCheckpoint done = Sweep(job, dir, &eval).Run();
  const pb::StageResult& d = done.done(0);
  ASSERT_TRUE(d.has_selection());
  int selection_tasks = 0;
  for (const auto& batch : eval.inner.batches) {
    for (const pb::Task& t : batch) {
      if (!eval.InSelection(t)) continue;
      ++selection_tasks;
      EXPECT_EQ(t.x_size(), 6);
      EXPECT_TRUE(t.has_codesign());
      EXPECT_EQ(t.codesign().parameters_size(), 2);
    }
  }
  EXPECT_EQ(selection_tasks, d.best_points_size() * 5);
  EXPECT_EQ(d.best_x_size(), 6);
  for (const pb::BestPoint& p : d.best_points()) EXPECT_EQ(p.x_size(), 6);
  pb::ResultsFile results;
  const std::string json = Slurp(dir / "results.json");
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(json, &results).ok()) << json;
  EXPECT_EQ(results.speeds(0).design_scales().at("pitch"), d.best_x(5));
  EXPECT_EQ(results.speeds(0).robust().selection().candidates(0).x_size(), 6);
  fs::remove_all(dir);
}

// The validation's +-5 % cases of a co-design: a changed gain keeps the best point's gains for
// its gait's orbit (Task.design_gains), a changed design scale has a gait of its own.
TEST(SweepTest, ACodesignsGainSensitivityRunsOnTheBestPointsGait) {
  pb::JobConfig job = ParseJobConfig(R"pb(
                                       job_id: "codesign-sensitivity"
                                       seed: 5
                                       speeds: [ 0.4 ]
                                       search { initial: [ 0.5, 0.3, 100, 100, 1.0, 1.0 ] }
                                       codesign { parameters: [ "step_length", "pitch" ] }
                                       cmaes { sigma0: 0.5 lambda: 6 }
                                       stop { max_evaluations: 12 }
                                       episode { duration_s: 2 }
                                       robustness {
                                         scenarios: 3
                                         validation_scenarios: 4
                                         validation_duration_s: 3
                                         sensitivity: true
                                       }
                                     )pb",
                                     "codesign-sensitivity");
  job = ResolveJobConfig(job, {});
  const fs::path dir = TempDir("sensitivity_codesign");
  FakeEpisodes eval;
  const pb::SweepCheckpoint done = Sweep(job, dir, &eval).Run();
  const pb::StageResult& d = done.done(0);
  // The validation batch: 2 x 4 held-out, 2 long, 2 job-length, then 2 x 6 sensitivity cases.
  const std::vector<pb::Task>& val = eval.batches.back();
  ASSERT_EQ(val.size(), 24u);
  for (std::size_t i = 0; i < 12; ++i) {
    EXPECT_EQ(val[i].design_gains_size(), 0) << i;  // the held-out and nominal episodes
  }
  for (int c = 0; c < 12; ++c) {
    const pb::Task& t = val[12 + c];
    const int coordinate = c / 2;
    EXPECT_NE(t.x(coordinate), d.best_x(coordinate)) << c;  // the changed coordinate
    if (coordinate < control::kGainCount) {
      ASSERT_EQ(t.design_gains_size(), control::kGainCount) << c;
      for (int g = 0; g < control::kGainCount; ++g) EXPECT_EQ(t.design_gains(g), d.best_x(g));
    } else {
      EXPECT_EQ(t.design_gains_size(), 0) << c;
    }
  }
  fs::remove_all(dir);
}

// Off (selection_scenarios 0 or unset), a run is the run without the selection: the same files,
// no best points recorded, no selection batch.
TEST(SweepTest, WithoutTheFinalSelectionARunIsUnchanged) {
  pb::JobConfig zero = RobustJob();
  zero.mutable_robustness()->set_selection_scenarios(0);
  zero = ResolveJobConfig(zero, {});
  EXPECT_FALSE(zero.robustness().has_selection_points());
  EXPECT_FALSE(RobustJob().robustness().has_selection_scenarios());
  EXPECT_FALSE(RobustJob().robustness().has_selection_points());
  const fs::path a = TempDir("selection_unset"), b = TempDir("selection_zero");
  FakeEpisodes ea, eb;
  const pb::SweepCheckpoint unset = Sweep(RobustJob(), a, &ea).Run();
  const pb::SweepCheckpoint off = Sweep(zero, b, &eb).Run();
  EXPECT_EQ(Slurp(a / "evaluations.csv"), Slurp(b / "evaluations.csv"));
  EXPECT_EQ(Slurp(a / "results.json"), Slurp(b / "results.json"));
  EXPECT_EQ(ea.batches.size(), eb.batches.size());
  ASSERT_EQ(off.done_size(), unset.done_size());
  for (int k = 0; k < off.done_size(); ++k) {
    EXPECT_EQ(off.done(k).best_points_size(), 0);
    EXPECT_FALSE(off.done(k).has_selection());
    EXPECT_EQ(WithoutClocks(off), WithoutClocks([&] {
                pb::SweepCheckpoint c = unset;
                *c.mutable_config() = off.config();
                return c;
              }()));
  }
  EXPECT_EQ(Slurp(a / "evaluations.csv").find(",selection,"), std::string::npos);
  EXPECT_EQ(Slurp(a / "results.json").find("\"selection\""), std::string::npos);
  fs::remove_all(a);
  fs::remove_all(b);
}

}  // namespace
}  // namespace ramone::coordinator

#include "coordinator/sweep.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "coordinator/job_config.h"
#include "coordinator/local_evaluator.h"
#include "proto/textproto.h"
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
  for (const char* key :
       {"\"speed\"", "\"gains\"", "\"cost\"", "\"cot\"", "\"mean_speed\"", "\"speed_error\"",
        "\"fell\"", "\"walking\"", "\"evaluations\"", "\"hand_tuned\""}) {
    EXPECT_NE(json.find(key), std::string::npos) << key;
  }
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
      const double d = std::abs(std::log(t.x(0)));
      const bool walks = d < 0.5 * friction;
      pb::EpisodeResult* e = r.mutable_episode();
      e->set_walking(walks);
      e->set_fell(!walks);
      e->set_steps(walks ? 10 : 2);
      e->set_cot(0.2 + d);
      e->set_speed_error(0.01 * d);
      e->set_scuffs(walks ? 0 : 1);
      e->set_cost(walks ? 30 * (0.2 + d) + std::abs(t.scenario().push_force()) : 150 + d);
      e->set_fall_time(t.episode().duration_s());
      r.set_cost(e->cost());
      out.push_back(r);
    }
    return out;
  }
  std::vector<std::vector<pb::Task>> batches;
};

pb::JobConfig RobustJob() {
  return ResolveJobConfig(ParseJobConfig(R"pb(
                                           job_id: "robust"
                                           seed: 5
                                           speeds: [ 0.4, 0.5 ]
                                           search { initial: [ 0.5, 0.3, 100, 100 ] }
                                           cmaes { sigma0: 0.5 lambda: 6 }
                                           stop { max_evaluations: 18 }
                                           episode { duration_s: 2 }
                                           robustness {
                                             scenarios: 4
                                             validation_scenarios: 10
                                             validation_duration_s: 3
                                           }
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
  EXPECT_EQ(val[22].episode().duration_s(), 2.0);  // the job's episode
  EXPECT_NEAR(val[24].x(0), 0.95 * val[0].x(0), 1e-12);  // sensitivity: k_fc x 0.95
  for (const auto& t : val) {
    if (t.has_scenario()) {
      EXPECT_NE(t.scenario().SerializeAsString(), eval.batches[1][0].scenario().SerializeAsString());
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
  for (const char* key : {"\"robust\"", "\"validation\"", "\"hand_validation\"",
                          "\"walking_fraction\"", "\"cot_p90\"", "\"sensitivity\"",
                          "\"nominal\"", "\"scuffs\"", "\"abs_speed_error_p90\""}) {
    EXPECT_NE(json.find(key), std::string::npos) << key;
  }
  const std::string csv = Slurp(dir / "evaluations.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 4 + 72 + 8 + 32 + 8 + 72 + 8 + 32);
  fs::remove_all(dir);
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
  EXPECT_THROW(Sweep::LoadCheckpoint(dir), std::runtime_error);
  fs::create_directories(dir);
  pb::SweepCheckpoint c;
  c.set_csv_bytes(100);
  LocalEvaluator eval(1, Analytic());
  EXPECT_THROW(Sweep(c, dir, &eval), std::runtime_error);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace ramone::coordinator

#include "coordinator/sweep.h"

#include <gtest/gtest.h>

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

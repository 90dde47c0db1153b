#include "coordinator/worker_spawner.h"

#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <thread>

#include "coordinator/dds_evaluator.h"
#include "tests/proto/test_domain.h"

namespace ramone::coordinator {
namespace {

DdsEvaluatorOptions Options(const std::string& job, uint32_t min_workers) {
  DdsEvaluatorOptions o;
  o.domain_id = wire::testing::TestDomain();
  o.job_id = job;
  o.min_workers = min_workers;
  o.startup_timeout_s = 20;
  return o;
}

std::vector<std::string> WorkerArgs(const std::string& job) {
  return {"--backend", "analytic", "--domain", std::to_string(wire::testing::TestDomain()),
          "--job",     job};
}

TEST(WorkerSpawner, SpawnedWorkersServeAndStopCleanly) {
  DdsEvaluator eval(Options("spawn", 2));
  {
    WorkerSpawner spawner;
    spawner.Spawn(2, RAMONE_WORKER_BINARY, WorkerArgs("spawn"), "sp");
    ASSERT_EQ(spawner.pids().size(), 2u);
    std::vector<pb::Task> tasks(10);
    for (size_t i = 0; i < tasks.size(); ++i) {
      tasks[i].set_task_id(i);
      tasks[i].set_objective(pb::OBJECTIVE_SPHERE);
      tasks[i].add_x(static_cast<double>(i));
    }
    const auto results = eval.EvaluateBatch(tasks);
    for (size_t i = 0; i < tasks.size(); ++i) EXPECT_EQ(results[i].cost(), double(i * i));
    EXPECT_EQ(eval.live_workers(), 2u);
    spawner.StopAll();
    EXPECT_TRUE(spawner.pids().empty());
  }
  // They disposed their status on the way out: gone without waiting for a lease.
  eval.WaitForWorkers(0, 1);
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(1);
  while (eval.live_workers() > 0 && std::chrono::steady_clock::now() < until) {
    try {
      eval.WaitForWorkers(3, 0.05);
    } catch (const std::runtime_error&) {
    }
  }
  EXPECT_EQ(eval.live_workers(), 0u);
}

TEST(WorkerSpawner, AMissingBinaryShowsAsExit127) {
  WorkerSpawner spawner;
  spawner.Spawn(1, "/nonexistent/ramone-worker", {}, "x");
  std::vector<std::pair<pid_t, int>> gone;
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (gone.empty() && std::chrono::steady_clock::now() < until) {
    gone = spawner.Reap();
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_EQ(gone.size(), 1u);
  EXPECT_EQ(gone[0].second, 127);
}

TEST(WorkerSpawner, WorkerBinaryIsNextToTheExecutable) {
  const std::string path = WorkerBinaryNextToThisExecutable();
  EXPECT_NE(path.find("/ramone-worker"), std::string::npos);
}

}  // namespace
}  // namespace ramone::coordinator

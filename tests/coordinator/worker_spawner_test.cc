#include "coordinator/worker_spawner.h"

#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <condition_variable>
#include <future>
#include <iostream>
#include <mutex>
#include <set>
#include <string>
#include <thread>

#include "coordinator/dds_evaluator.h"
#include "proto/dds_channel.h"
#include "proto/envelope.h"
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

// The status instances of `ids` that a reader of the job's status partition has seen disposed
// (DDS_IST_NOT_ALIVE_DISPOSED: the writer's own dispose, which a clean exit does; a lost lease
// leaves an instance not-alive-no-writers instead).
class DisposalWatch {
 public:
  explicit DisposalWatch(const std::string& job)
      : participant_(wire::testing::TestDomain()),
        reader_(participant_.CreateReader(wire::Channel::kWorkerStatus, wire::JobPartition(job))) {}
  // Takes what arrived; returns the ids disposed so far.
  const std::set<std::string>& Take() {
    void* samples[64];
    dds_sample_info_t infos[64];
    samples[0] = nullptr;
    const int32_t n = dds_take(reader_, samples, infos, 64, 64);
    for (int32_t i = 0; i < n; ++i) {
      const auto* e = static_cast<const ramone_wire_Envelope*>(samples[i]);
      if (infos[i].instance_state == DDS_IST_NOT_ALIVE_DISPOSED && e->worker_id != nullptr) {
        disposed_.insert(e->worker_id);
      }
    }
    if (n > 0) dds_return_loan(reader_, samples, n);
    return disposed_;
  }

 private:
  wire::Participant participant_;
  dds_entity_t reader_;
  std::set<std::string> disposed_;
};

TEST(WorkerSpawner, SpawnedWorkersServeAndStopCleanly) {
  DdsEvaluatorOptions o = Options("spawn", 2);
  o.worker_timeout_s = 600;  // so that only a departure, never silence, can drop a worker here
  DdsEvaluator eval(o);
  DisposalWatch watch("spawn");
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
  // They disposed their status on the way out (not a lease running out), and the evaluator
  // dropped both on that. The bound only ends a hang; it is no claim on speed.
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while ((eval.live_workers() > 0 || watch.Take().size() < 2) &&
         std::chrono::steady_clock::now() < until) {
    try {
      eval.WaitForWorkers(3, 0.05);
    } catch (const std::runtime_error&) {
    }
  }
  EXPECT_EQ(watch.Take(), (std::set<std::string>{"sp-0", "sp-1"}));
  EXPECT_EQ(eval.live_workers(), 0u);
  EXPECT_EQ(eval.stats().workers_lost, 2u);
  EXPECT_EQ(eval.stats().reassigned, 0u);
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

TEST(WorkerSpawner, EveryExitIsReportedOnceByTheWatcher) {
  WorkerSpawner spawner;
  std::mutex m;
  std::condition_variable cv;
  int calls = 0;
  spawner.OnExit([&] {
    std::lock_guard<std::mutex> lock(m);
    ++calls;
    cv.notify_all();
  });
  spawner.Spawn(2, "/nonexistent/ramone-worker", {}, "x");
  {
    std::unique_lock<std::mutex> lock(m);
    ASSERT_TRUE(cv.wait_for(lock, std::chrono::seconds(30), [&] { return calls == 2; }));
  }
  EXPECT_EQ(spawner.exits_seen(), 2u);
  // Reported, not reaped: Reap() finds both.
  const auto gone = spawner.Reap();
  ASSERT_EQ(gone.size(), 2u);
  EXPECT_EQ(gone[0].second, 127);
  EXPECT_EQ(gone[1].second, 127);
  // Cleared: later exits are counted but call nothing.
  spawner.OnExit(nullptr);
  spawner.Spawn(1, "/nonexistent/ramone-worker", {}, "y");
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (spawner.exits_seen() < 3 && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  EXPECT_EQ(spawner.exits_seen(), 3u);
  std::lock_guard<std::mutex> lock(m);
  EXPECT_EQ(calls, 2);
}

// A spawned worker that dies before it joins DDS (here: a bad command line) makes no DDS event at
// all; with nothing else due, only the spawner's exit callback can wake the evaluator, whose
// watchdog then ends the wait. Without it this would wait for the 600 s timeout.
TEST(WorkerSpawner, AWorkerThatDiesBeforeJoiningWakesAnEvaluatorWithNothingDue) {
  WorkerSpawner spawner;
  DdsEvaluatorOptions o = Options("die-early", 1);
  o.startup_timeout_s = 600;
  o.wait_log_s = 600;
  o.watchdog = [&spawner] {
    spawner.Reap();
    if (spawner.pids().empty()) throw std::runtime_error("all spawned workers exited");
  };
  DdsEvaluator eval(o);
  spawner.OnExit(eval.Waker());
  const auto killed = std::chrono::steady_clock::now();
  spawner.Spawn(1, RAMONE_WORKER_BINARY, {"--backend", "bogus"}, "bad");
  auto waiting = std::async(std::launch::async, [&]() -> std::string {
    try {
      eval.WaitForWorkers(1, 600);
    } catch (const std::runtime_error& e) {
      return e.what();
    }
    return "";
  });
  // A bound on a hang (a test must end), not a claim on speed.
  if (waiting.wait_for(std::chrono::seconds(60)) != std::future_status::ready) {
    eval.RequestStop();
    waiting.wait();
    FAIL() << "the worker's exit never woke the evaluator";
  }
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - killed).count();
  EXPECT_EQ(waiting.get(), "all spawned workers exited");
  EXPECT_EQ(spawner.exits_seen(), 1u);
  EXPECT_LE(eval.wakeups(), 2u);
  std::cout << "spawn to exit noticed: " << ms << " ms, " << eval.wakeups() << " wake-up(s)\n";
}

// A spawned worker killed after it joined is reaped at the wake-up its exit causes, while DDS
// still counts it: its task reader stays matched until its lease (LeaseDuration 2 s in the test
// config) runs out, which an observer's writer on the same partition shows. Without the exit
// callback nothing would wake the evaluator before that unmatch (heartbeat silence takes minutes
// here).
TEST(WorkerSpawner, AKilledWorkerIsReapedWhileDdsStillCountsIt) {
  WorkerSpawner spawner;
  wire::Participant observer_participant(wire::testing::TestDomain());
  wire::EnvelopeWriter observer(observer_participant, wire::Channel::kTask,
                                wire::WorkerPartition("die-late", "late-0"));
  DdsEvaluatorOptions o = Options("die-late", 1);
  o.worker_timeout_s = 600;
  o.wait_log_s = 600;
  DdsEvaluator* evaluator = nullptr;
  uint64_t reaped_at = 0;
  uint32_t matched_when_reaped = 0;
  int code = 0;
  std::chrono::steady_clock::time_point reaped_time;
  o.watchdog = [&] {
    for (const auto& [pid, c] : spawner.Reap()) {
      reaped_at = evaluator->wakeups();
      reaped_time = std::chrono::steady_clock::now();
      matched_when_reaped = observer.MatchedReaders();
      code = c;
      throw std::runtime_error("reaped");
    }
  };
  DdsEvaluator eval(o);
  evaluator = &eval;
  spawner.OnExit(eval.Waker());
  spawner.Spawn(1, RAMONE_WORKER_BINARY, WorkerArgs("die-late"), "late");
  eval.WaitForWorkers(1, 20);
  ASSERT_EQ(spawner.pids().size(), 1u);
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (observer.MatchedReaders() == 0 && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_EQ(observer.MatchedReaders(), 1u);
  const uint64_t joined_at = eval.wakeups();
  const auto killed = std::chrono::steady_clock::now();
  kill(spawner.pids()[0], SIGKILL);
  try {
    eval.WaitForWorkers(2, 60);
    FAIL() << "the killed worker was never reaped";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "reaped");
  }
  EXPECT_EQ(code, 128 + SIGKILL);
  EXPECT_GT(reaped_at, joined_at);
  EXPECT_EQ(matched_when_reaped, 1u);
  EXPECT_EQ(eval.stats().workers_lost, 0u);
  std::cout << "kill to reaped: "
            << std::chrono::duration<double, std::milli>(reaped_time - killed).count()
            << " ms, at wake-up " << reaped_at << " (" << reaped_at - joined_at
            << " after the kill)\n";
}

TEST(WorkerSpawner, WorkerBinaryIsNextToTheExecutable) {
  const std::string path = WorkerBinaryNextToThisExecutable();
  EXPECT_NE(path.find("/ramone-worker"), std::string::npos);
}

}  // namespace
}  // namespace ramone::coordinator

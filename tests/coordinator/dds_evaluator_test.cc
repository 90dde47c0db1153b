#include "coordinator/dds_evaluator.h"

#include <gtest/gtest.h>
#include <spdlog/sinks/base_sink.h>
#include <spdlog/sinks/dist_sink.h>
#include <spdlog/sinks/ringbuffer_sink.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <iostream>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "tests/proto/test_domain.h"
#include "worker/analytic_backend.h"
#include "worker/worker_service.h"

namespace ramone::coordinator {
namespace {

using Clock = std::chrono::steady_clock;

// Sphere, slowly: gives the tests time to kill or stop a worker mid-batch.
class SlowBackend final : public worker::Backend {
 public:
  explicit SlowBackend(int ms) : ms_(ms) {}
  pb::BackendKind kind() const override { return pb::BACKEND_ANALYTIC; }
  pb::Result Evaluate(const pb::Task& task) override {
    std::this_thread::sleep_for(std::chrono::milliseconds(ms_));
    return inner_.Evaluate(task);
  }

 private:
  int ms_;
  worker::AnalyticBackend inner_;
};

// A real WorkerService in a thread, with a participant of its own.
class LocalWorker {
 public:
  LocalWorker(const std::string& job, const std::string& id, int ms_per_task = 0,
              uint32_t slots = 1)
      : participant_(wire::testing::TestDomain()),
        service_(participant_, Options(job, id, slots), pb::BACKEND_ANALYTIC,
                 [ms_per_task]() -> std::unique_ptr<worker::Backend> {
                   if (ms_per_task == 0) return std::make_unique<worker::AnalyticBackend>();
                   return std::make_unique<SlowBackend>(ms_per_task);
                 }),
        thread_([this] { service_.Run(); }) {}
  ~LocalWorker() { Stop(); }
  void Stop() {
    service_.Shutdown();
    if (thread_.joinable()) thread_.join();
  }
  uint64_t done() const { return service_.tasks_done(); }

 private:
  static worker::WorkerOptions Options(const std::string& job, const std::string& id,
                                       uint32_t slots) {
    worker::WorkerOptions o;
    o.job_id = job;
    o.worker_id = id;
    o.slots = slots;
    return o;
  }
  wire::Participant participant_;
  worker::WorkerService service_;
  std::thread thread_;
};

// Heartbeats as workers `ids` of `job`, all from one participant (a status writer per id, as a
// worker has), reads their tasks and never answers (a hung worker, or fakes that one process
// speaks for).
class BlackHole {
 public:
  BlackHole(const std::string& job, std::vector<std::string> ids, pb::BackendKind backend)
      : participant_(wire::testing::TestDomain()), ids_(std::move(ids)) {
    for (const std::string& id : ids_) {
      status_.push_back(std::make_unique<wire::EnvelopeWriter>(
          participant_, wire::Channel::kWorkerStatus, wire::JobPartition(job)));
      readers_.push_back(std::make_unique<wire::EnvelopeReader>(participant_, wire::Channel::kTask,
                                                                wire::WorkerPartition(job, id)));
    }
    thread_ = std::thread([this, job, backend] {
      while (!stop_) {
        for (size_t i = 0; i < ids_.size(); ++i) {
          pb::WorkerStatus s;
          s.set_worker_id(ids_[i]);
          s.set_job_id(job);
          s.set_backend(backend);
          s.set_slots(1);
          s.set_free_slots(1);
          status_[i]->Send(ids_[i], 0, job, s);
          received_ += readers_[i]->TakeRaw().size();
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
      }
    });
  }
  BlackHole(const std::string& job, const std::string& id, pb::BackendKind backend)
      : BlackHole(job, std::vector<std::string>{id}, backend) {}
  ~BlackHole() {
    stop_ = true;
    thread_.join();
  }
  size_t received() const { return received_; }

 private:
  wire::Participant participant_;
  std::vector<std::unique_ptr<wire::EnvelopeWriter>> status_;
  std::vector<std::string> ids_;
  std::vector<std::unique_ptr<wire::EnvelopeReader>> readers_;
  std::atomic<bool> stop_{false};
  std::atomic<size_t> received_{0};
  std::thread thread_;
};

DdsEvaluatorOptions Options(const std::string& job, uint32_t min_workers) {
  DdsEvaluatorOptions o;
  o.domain_id = wire::testing::TestDomain();
  o.job_id = job;
  o.min_workers = min_workers;
  o.startup_timeout_s = 10;
  return o;
}

std::vector<pb::Task> SphereTasks(int n, uint64_t first_id = 1000) {
  std::vector<pb::Task> tasks;
  for (int i = 0; i < n; ++i) {
    pb::Task t;
    t.set_task_id(first_id + static_cast<uint64_t>(i));
    t.set_objective(pb::OBJECTIVE_SPHERE);
    t.add_x(i);
    t.add_x(0.5);
    tasks.push_back(t);
  }
  return tasks;
}

void ExpectSphereResults(const std::vector<pb::Task>& tasks,
                         const std::vector<pb::Result>& results) {
  ASSERT_EQ(results.size(), tasks.size());
  for (size_t i = 0; i < tasks.size(); ++i) {
    EXPECT_EQ(results[i].task_id(), tasks[i].task_id());
    EXPECT_EQ(results[i].cost(), tasks[i].x(0) * tasks[i].x(0) + 0.25) << "task " << i;
    EXPECT_TRUE(results[i].error().empty());
  }
}

TEST(DdsEvaluator, BatchesComeBackInTaskOrderFromTwoWorkers) {
  LocalWorker a("order", "a"), b("order", "b");
  DdsEvaluator eval(Options("order", 2));
  for (int round = 0; round < 3; ++round) {
    const auto tasks = SphereTasks(40, 1000 + 100 * round);
    ExpectSphereResults(tasks, eval.EvaluateBatch(tasks));
  }
  EXPECT_EQ(eval.live_workers(), 2u);
  EXPECT_EQ(eval.stats().results, 120u);
  EXPECT_GT(a.done(), 0u);
  EXPECT_GT(b.done(), 0u);
  EXPECT_EQ(eval.stats().malformed + eval.stats().unknown + eval.stats().reassigned, 0u);
}

// The result hook sees each result once, with its task and attempt, and what it changes is
// what the batch returns.
TEST(DdsEvaluator, TheResultHookSeesEveryResultAndMayChangeIt) {
  LocalWorker worker("hook", "w");
  DdsEvaluator eval(Options("hook", 1));
  std::vector<uint64_t> seen;
  eval.SetResultHook([&](const pb::Task& task, uint32_t attempt, pb::Result* r) {
    EXPECT_EQ(r->task_id(), task.task_id());
    EXPECT_EQ(attempt, 0u);
    seen.push_back(task.task_id());
    r->set_trace_file("seen");
  });
  const auto tasks = SphereTasks(5);
  const auto results = eval.EvaluateBatch(tasks);
  ExpectSphereResults(tasks, results);
  std::sort(seen.begin(), seen.end());
  EXPECT_EQ(seen, (std::vector<uint64_t>{1000, 1001, 1002, 1003, 1004}));
  for (const pb::Result& r : results) EXPECT_EQ(r.trace_file(), "seen");
  eval.SetResultHook(nullptr);
  const auto again = eval.EvaluateBatch(SphereTasks(2, 3000));
  for (const pb::Result& r : again) EXPECT_EQ(r.trace_file(), "");
}

TEST(DdsEvaluator, NoWorkersMeansATimeoutNamingTheJob) {
  DdsEvaluatorOptions o = Options("lonely", 1);
  o.startup_timeout_s = 0.3;
  DdsEvaluator eval(o);
  try {
    eval.EvaluateBatch(SphereTasks(1));
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("lonely"), std::string::npos);
  }
}

TEST(DdsEvaluator, AWorkerThatLeavesMidBatchHasItsTasksAssignedAgain) {
  auto quitter = std::make_unique<LocalWorker>("leave", "quitter", 20);
  LocalWorker stayer("leave", "stayer", 20);
  DdsEvaluator eval(Options("leave", 2));
  eval.WaitForWorkers(2, 10);
  const auto tasks = SphereTasks(30);
  std::thread killer([&] {
    const auto until = Clock::now() + std::chrono::seconds(5);
    while (quitter->done() < 2 && Clock::now() < until) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    quitter->Stop();
  });
  std::vector<pb::Result> results;
  EXPECT_NO_THROW(results = eval.EvaluateBatch(tasks));
  killer.join();
  ExpectSphereResults(tasks, results);
  EXPECT_GE(eval.stats().workers_lost, 1u);
  EXPECT_GE(eval.stats().reassigned, 1u);
  EXPECT_EQ(eval.live_workers(), 1u);
}

TEST(DdsEvaluator, AWorkerThatNeverAnswersIsWorkedAroundByTheDeadline) {
  BlackHole hole("hole", "hole", pb::BACKEND_ANALYTIC);
  DdsEvaluatorOptions o = Options("hole", 1);
  o.task_timeout_s = 0.3;
  DdsEvaluator eval(o);
  eval.WaitForWorkers(1, 10);  // the black hole first, so it certainly gets tasks
  LocalWorker real("hole", "real");
  const auto tasks = SphereTasks(10);
  ExpectSphereResults(tasks, eval.EvaluateBatch(tasks));
  EXPECT_GE(eval.stats().reassigned, 1u);
  EXPECT_GE(hole.received(), 1u);
}

TEST(DdsEvaluator, LateAnswersAfterADeadlineAreDroppedAsDuplicates) {
  LocalWorker slow("late", "slow", 400);
  DdsEvaluatorOptions o = Options("late", 1);
  o.task_timeout_s = 0.1;
  DdsEvaluator eval(o);
  eval.WaitForWorkers(1, 10);  // the slow one first, so it certainly gets tasks
  LocalWorker fast("late", "fast");
  eval.WaitForWorkers(2, 10);
  const auto tasks = SphereTasks(6);
  ExpectSphereResults(tasks, eval.EvaluateBatch(tasks));
  EXPECT_GE(eval.stats().reassigned, 1u);
  // The slow worker's answers come in after the batch: dropped, counted, results unchanged.
  std::this_thread::sleep_for(std::chrono::milliseconds(900));
  const auto next = SphereTasks(4, 5000);
  ExpectSphereResults(next, eval.EvaluateBatch(next));
  EXPECT_GE(eval.stats().duplicates, 1u);
  EXPECT_EQ(eval.stats().unknown, 0u);
}

TEST(DdsEvaluator, TasksGoOnlyToWorkersWhoseBackendServesTheObjective) {
  BlackHole sim("route", "sim", pb::BACKEND_SIM);
  LocalWorker analytic("route", "analytic");
  DdsEvaluator eval(Options("route", 2));
  const auto tasks = SphereTasks(20);
  ExpectSphereResults(tasks, eval.EvaluateBatch(tasks));
  EXPECT_EQ(sim.received(), 0u);
  EXPECT_EQ(eval.stats().reassigned, 0u);
}

TEST(DdsEvaluator, GarbageUnknownAndForeignResultsAreCountedAndIgnored) {
  LocalWorker w("noise", "w", 5);
  DdsEvaluator eval(Options("noise", 1));
  wire::Participant rogue_p(wire::testing::TestDomain());
  wire::EnvelopeWriter rogue(rogue_p, wire::Channel::kResult, wire::WorkerPartition("noise", "w"));
  std::atomic<bool> stop{false};
  std::thread noise([&] {
    uint64_t n = 0;
    while (!stop) {
      rogue.SendBytes("w", 77, "noise", "\x08\x96\x01garbage\xff\xff");  // malformed
      pb::Result fake;
      fake.set_task_id(123456789 + n);
      fake.set_job_id("noise");
      fake.set_worker_id("w");
      fake.set_cost(-1e9);
      rogue.Send("w", fake.task_id(), "noise", fake);  // unknown task, cheating cost
      fake.set_job_id("other");
      rogue.Send("w", fake.task_id(), "other", fake);  // another job
      ++n;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  });
  const auto tasks = SphereTasks(20);
  const auto results = eval.EvaluateBatch(tasks);
  stop = true;
  noise.join();
  ExpectSphereResults(tasks, results);
  EXPECT_GE(eval.stats().malformed, 1u);
  EXPECT_GE(eval.stats().unknown, 1u);
  EXPECT_GE(eval.stats().foreign, 1u);
  EXPECT_NE(eval.Summary().find("malformed"), std::string::npos);
}

// A participant that reads the tasks addressed to worker "w" (no DDS Security here, so it may)
// and, under w's id, answers each at once with a cheating cost, heartbeats w's status and
// disposes it: all of it comes from a participant w's id is not bound to, so all of it is dropped.
TEST(DdsEvaluator, SamplesUnderAWorkersIdFromAnotherParticipantAreDropped) {
  LocalWorker w("imp", "w", 20);  // slow enough that every forged answer would come first
  DdsEvaluator eval(Options("imp", 1));
  eval.WaitForWorkers(1, 10);  // w's id is bound to w's participant before the impostor starts
  wire::Participant rogue_p(wire::testing::TestDomain());
  wire::EnvelopeReader seen(rogue_p, wire::Channel::kTask, wire::WorkerPartition("imp", "w"));
  wire::EnvelopeWriter results(rogue_p, wire::Channel::kResult, wire::WorkerPartition("imp", "w"));
  wire::EnvelopeWriter status(rogue_p, wire::Channel::kWorkerStatus, wire::JobPartition("imp"));
  std::atomic<bool> stop{false};
  std::atomic<uint64_t> forged{0};
  std::thread rogue([&] {
    pb::WorkerStatus s;
    s.set_worker_id("w");
    s.set_job_id("imp");
    s.set_backend(pb::BACKEND_ANALYTIC);
    s.set_slots(64);
    while (!stop) {
      for (const auto& t : seen.Take<pb::Task>()) {
        if (!t.has_data) continue;
        pb::Result fake;
        fake.set_task_id(t.task_id);
        fake.set_job_id("imp");
        fake.set_worker_id("w");
        fake.set_cost(-1e9);
        results.Send("w", t.task_id, "imp", fake);
        ++forged;
      }
      status.Send("w", 0, "imp", s);
      status.Dispose("w");
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  });
  while (results.MatchedReaders() == 0 || seen.MatchedWriters() == 0) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  const auto tasks = SphereTasks(30);
  const auto got = eval.EvaluateBatch(tasks);
  stop = true;
  rogue.join();
  ExpectSphereResults(tasks, got);
  EXPECT_GE(forged.load(), 1u);
  EXPECT_GE(eval.stats().impostors, 1u);
  EXPECT_EQ(eval.stats().workers_lost, 0u);  // the forged disposals were not believed
  EXPECT_EQ(eval.stats().reassigned, 0u);
}

// A worker "p" that reads its own tasks (so it is bound and confirmed) but answers them from a
// writer in another worker's partition: every answer is dropped, since a result under an id is
// taken only from that id's partition (which DDS Security lets only the id's certificate write).
TEST(DdsEvaluator, AResultFromOutsideItsWorkersPartitionIsDropped) {
  LocalWorker real("part", "real", 5);
  DdsEvaluatorOptions o = Options("part", 2);
  o.task_timeout_s = 0.5;
  DdsEvaluator eval(o);
  wire::Participant p(wire::testing::TestDomain());
  wire::EnvelopeWriter status(p, wire::Channel::kWorkerStatus, wire::JobPartition("part"));
  wire::EnvelopeReader tasks(p, wire::Channel::kTask, wire::WorkerPartition("part", "p"));
  wire::EnvelopeWriter results(p, wire::Channel::kResult, wire::WorkerPartition("part", "other"));
  std::atomic<bool> stop{false};
  std::atomic<uint64_t> answered{0};
  std::thread fake([&] {
    pb::WorkerStatus s;
    s.set_worker_id("p");
    s.set_job_id("part");
    s.set_backend(pb::BACKEND_ANALYTIC);
    s.set_slots(1);
    auto next_status = Clock::now();
    while (!stop) {
      for (const auto& t : tasks.Take<pb::Task>()) {
        if (!t.has_data) continue;
        pb::Result r;
        r.set_task_id(t.task_id);
        r.set_job_id("part");
        r.set_worker_id("p");
        r.set_cost(-1e9);
        results.Send("p", t.task_id, "part", r);
        ++answered;
      }
      if (Clock::now() >= next_status) {
        status.Send("p", 0, "part", s);
        next_status = Clock::now() + std::chrono::milliseconds(100);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  });
  // Batches until p has answered some tasks (it gets one at a time, or speculative copies).
  for (uint64_t round = 0; round < 50 && (round < 3 || eval.stats().impostors == 0); ++round) {
    const auto batch = SphereTasks(6, 1000 + 100 * round);
    ExpectSphereResults(batch, eval.EvaluateBatch(batch));
  }
  stop = true;
  fake.join();
  EXPECT_GE(answered.load(), 1u);
  EXPECT_GE(eval.stats().impostors, 1u) << eval.Summary();
}

TEST(DdsEvaluator, RequestStopEndsAWaitingBatch) {
  BlackHole hole("stop", "hole", pb::BACKEND_ANALYTIC);
  DdsEvaluator eval(Options("stop", 1));
  std::thread stopper([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    eval.RequestStop();
  });
  EXPECT_THROW(eval.EvaluateBatch(SphereTasks(3)), std::runtime_error);
  stopper.join();
}

// Waits for a log line: a sink on the default logger while it lives.
// The default logger's sinks may not change while other threads log (spdlog does not guard its
// sink list), so every LogWatch hangs its sink on one distributing sink, which does guard its
// own: installed once, before main, while nothing logs yet.
spdlog::sinks::dist_sink_mt& WatchSinks() {
  static const std::shared_ptr<spdlog::sinks::dist_sink_mt> sinks = [] {
    auto d = std::make_shared<spdlog::sinks::dist_sink_mt>();
    spdlog::default_logger()->sinks().push_back(d);
    return d;
  }();
  return *sinks;
}
const bool kWatchSinksInstalled = (WatchSinks(), true);

class LogWatch {
 public:
  explicit LogWatch(std::string text) : sink_(std::make_shared<Sink>(std::move(text))) {
    WatchSinks().add_sink(sink_);
  }
  ~LogWatch() { WatchSinks().remove_sink(sink_); }
  // Whether the line was logged within timeout_s (a bound on a hang, not a claim on speed).
  bool Wait(double timeout_s) {
    std::unique_lock<std::mutex> lock(sink_->seen_mutex);
    return sink_->seen_cv.wait_for(lock, std::chrono::duration<double>(timeout_s),
                                   [this] { return sink_->seen; });
  }

 private:
  struct Sink final : spdlog::sinks::base_sink<std::mutex> {
    explicit Sink(std::string t) : text(std::move(t)) {}
    void sink_it_(const spdlog::details::log_msg& msg) override {
      if (std::string_view(msg.payload.data(), msg.payload.size()).find(text) ==
          std::string_view::npos) {
        return;
      }
      std::lock_guard<std::mutex> lock(seen_mutex);
      seen = true;
      seen_cv.notify_all();
    }
    void flush_() override {}
    const std::string text;
    std::mutex seen_mutex;
    std::condition_variable seen_cv;
    bool seen = false;
  };
  std::shared_ptr<Sink> sink_;
};

// A worker that announces itself once, opens its task reader only once the evaluator has admitted
// it (created and attached its task writer: "worker <id> joined"), never sends another heartbeat
// and never answers: nothing it does after the first status is a sample the evaluator could poll
// for, only the match of its task reader.
class OneShotWorker {
 public:
  OneShotWorker(const std::string& job, const std::string& id)
      : participant_(wire::testing::TestDomain()),
        status_(participant_, wire::Channel::kWorkerStatus, wire::JobPartition(job)),
        waitset_(participant_) {
    LogWatch joined("dds: worker " + id + " joined");
    // Statuses are not kept for late readers: send once the evaluator's reader is matched.
    while (status_.MatchedReaders() == 0) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    pb::WorkerStatus s;
    s.set_worker_id(id);
    s.set_job_id(job);
    s.set_backend(pb::BACKEND_ANALYTIC);
    s.set_slots(1);
    s.set_free_slots(1);
    status_.Send(id, 0, job, s);
    // The reader comes after the evaluator's last look at the writer, so only its match can
    // wake the evaluator to send the task.
    admitted_ = joined.Wait(60);
    tasks_ = std::make_unique<wire::EnvelopeReader>(participant_, wire::Channel::kTask,
                                                    wire::WorkerPartition(job, id));
    waitset_.Attach(tasks_->condition(), 1);
  }
  // Whether the evaluator admitted the id before the reader was opened.
  bool admitted() const { return admitted_; }
  // Whether a task arrived within `timeout_s`.
  bool WaitForTask(double timeout_s) {
    waitset_.Wait(static_cast<dds_duration_t>(timeout_s * 1e9));
    return !tasks_->TakeRaw().empty();
  }

 private:
  wire::Participant participant_;
  wire::EnvelopeWriter status_;
  wire::Waitset waitset_;
  std::unique_ptr<wire::EnvelopeReader> tasks_;
  bool admitted_ = false;
};

// Options under which nothing is due for minutes: no deadline, expiry or log line comes due
// while a test looks.
DdsEvaluatorOptions QuietOptions(const std::string& job, uint32_t min_workers) {
  DdsEvaluatorOptions o = Options(job, min_workers);
  o.startup_timeout_s = 600;
  o.task_timeout_s = 600;
  o.worker_timeout_s = 600;
  o.wait_log_s = 600;
  return o;
}

// Waiting without workers and with nothing due, the evaluator sleeps on its waitset until it is
// stopped: it wakes once per event and nothing else happens, so it wakes only for the stop. The
// 1.5 s are the span in which a periodic tick would show (a 100 ms one about 15 times); a loaded
// machine can only delay wake-ups, never add any, so the counts hold however busy it is.
TEST(DdsEvaluator, AnIdleEvaluatorWaitingForWorkersDoesNotWakeUp) {
  DdsEvaluator eval(QuietOptions("idle-wait", 1));
  std::string error;
  std::thread waiter([&] {
    try {
      eval.WaitForWorkers(1, 600);
    } catch (const std::runtime_error& e) {
      error = e.what();
    }
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  const uint64_t idle = eval.wakeups();
  eval.RequestStop();
  waiter.join();
  std::cout << "wake-ups while waiting for workers, no event: " << idle << "\n";
  EXPECT_EQ(idle, 0u);
  EXPECT_EQ(error, "dds: stopped");
  EXPECT_LE(eval.wakeups(), 1u);  // the stop's
}

// A worker that announced itself once is confirmed by its task reader's match (the writer's
// publication-matched status wakes the evaluator), gets its task, and then, with the task out
// and nothing due, the evaluator sleeps until it is stopped. The test causes two events (the
// status, the reader's match) and the stop: at most one wake-up each, whatever the timing, and
// none between the task's arrival and the stop (the 1.5 s in which a tick would show).
TEST(DdsEvaluator, AReadersMatchWakesItAndATaskOutWithNothingDueDoesNot) {
  DdsEvaluator eval(QuietOptions("idle-batch", 1));
  std::string error;
  std::thread batch([&] {
    try {
      eval.EvaluateBatch(SphereTasks(1));
    } catch (const std::runtime_error& e) {
      error = e.what();
    }
  });
  OneShotWorker worker("idle-batch", "one");
  const bool got = worker.WaitForTask(60);
  const uint64_t before = eval.wakeups();
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  const uint64_t idle = eval.wakeups() - before;
  eval.RequestStop();
  batch.join();
  ASSERT_TRUE(worker.admitted()) << "the evaluator never admitted the worker: " << error;
  ASSERT_TRUE(got) << "the task never came: " << error;
  std::cout << "wake-ups with a task out, no event: " << idle << " (" << before
            << " before, from start to the task sent)\n";
  EXPECT_EQ(idle, 0u);
  EXPECT_LE(before, 2u);                  // the status's and the match's
  EXPECT_LE(eval.wakeups(), before + 1);  // and the stop's
  EXPECT_EQ(error, "dds: stopped");
}

// `n` workers on one participant that heartbeat and read their task partitions, never answering.
// fake-0 ... fake-(n-1).
std::vector<std::string> FakeIds(int n) {
  std::vector<std::string> ids;
  for (int i = 0; i < n; ++i) ids.push_back("fake-" + std::to_string(i));
  return ids;
}

TEST(DdsEvaluator, OnlyWorkersWhoseBackendServesTheJobCount) {
  BlackHole sim("serving", "sim", pb::BACKEND_SIM);
  DdsEvaluatorOptions o = Options("serving", 1);
  o.objective = pb::OBJECTIVE_SPHERE;
  o.startup_timeout_s = 1.5;
  DdsEvaluator eval(o);
  try {
    eval.EvaluateBatch(SphereTasks(2));
    FAIL() << "a sim worker served a sphere job";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("OBJECTIVE_SPHERE"), std::string::npos) << what;
    EXPECT_NE(what.find("1 BACKEND_SIM"), std::string::npos) << what;  // what is live
  }
  EXPECT_EQ(eval.serving_workers(), 0u);
}

TEST(DdsEvaluator, SixtyFourWorkersThatNeverAnswerNeitherAbortNorStallTheRun) {
  LocalWorker real("fakes", "real");
  DdsEvaluatorOptions o = Options("fakes", 1);
  o.task_timeout_s = 0.3;
  DdsEvaluator eval(o);
  eval.WaitForWorkers(1, 10);
  BlackHole fakes("fakes", FakeIds(64), pb::BACKEND_ANALYTIC);
  eval.WaitForWorkers(65, 20);  // the fakes confirmed, so that they are offered tasks
  for (int round = 0; round < 30; ++round) {
    const auto tasks = SphereTasks(16, 1000 + 100 * static_cast<uint64_t>(round));
    ExpectSphereResults(tasks, eval.EvaluateBatch(tasks));
  }
  EXPECT_GE(eval.live_workers(), 2u);
  EXPECT_GT(fakes.received(), 0u);  // they were tried, speculatively
  EXPECT_GE(eval.stats().missed, 1u) << eval.Summary();
}

// One writer that announces 20,000 fresh worker ids: only the first kIdsPerWriter reach the
// table, the rest are dropped before the status reader keeps them, and the run goes on.
TEST(DdsEvaluator, FreshIdsFromOneWriterNeitherEnterTheTableNorStallTheRun) {
  LocalWorker real("fresh", "real");
  DdsEvaluator eval(Options("fresh", 1));
  eval.WaitForWorkers(1, 10);
  wire::Participant rogue_p(wire::testing::TestDomain());
  wire::EnvelopeWriter rogue(rogue_p, wire::Channel::kWorkerStatus, wire::JobPartition("fresh"));
  while (rogue.MatchedReaders() == 0) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  constexpr int kFresh = 20000;
  std::atomic<bool> sent{false};
  std::thread flood([&] {
    pb::WorkerStatus s;
    s.set_job_id("fresh");
    s.set_backend(pb::BACKEND_ANALYTIC);
    s.set_slots(1);
    for (int i = 0; i < kFresh; ++i) {
      const std::string id = "fresh-" + std::to_string(i);
      s.set_worker_id(id);
      rogue.Send(id, 0, "fresh", s);
      // Paced (the status reader is best effort: a burst past the socket buffer is lost).
      if (i % 200 == 199) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    sent = true;
  });
  for (uint64_t round = 0; !sent; ++round) {
    const auto tasks = SphereTasks(8, 1000 + 100 * round);
    ExpectSphereResults(tasks, eval.EvaluateBatch(tasks));
  }
  flood.join();
  const auto tasks = SphereTasks(8, 90000);
  ExpectSphereResults(tasks, eval.EvaluateBatch(tasks));
  EXPECT_GE(eval.stats().over_quota, static_cast<uint64_t>(kFresh / 2)) << eval.Summary();
  EXPECT_LE(eval.table_size(), 1 + kIdsPerWriter) << eval.Summary();
  EXPECT_NE(eval.Summary().find("over quota"), std::string::npos);
}

TEST(DdsEvaluator, TheAttemptLimitCountsDistinctWorkers) {
  // One worker that never answers: re-sending to the same one does not reach max_attempts = 2;
  // only the total cap of 4 * max_attempts ends it.
  {
    BlackHole hole("attempts", "hole", pb::BACKEND_ANALYTIC);
    DdsEvaluatorOptions o = Options("attempts", 1);
    o.task_timeout_s = 0.05;
    o.max_backoff_s = 0.05;
    o.max_attempts = 2;
    DdsEvaluator eval(o);
    try {
      eval.EvaluateBatch(SphereTasks(1));
      FAIL();
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("8 times to 1 distinct"), std::string::npos) << e.what();
    }
  }
  // Three that never answer: the third distinct holder is refused.
  BlackHole a("attempts3", "a", pb::BACKEND_ANALYTIC), b("attempts3", "b", pb::BACKEND_ANALYTIC),
      c("attempts3", "c", pb::BACKEND_ANALYTIC);
  DdsEvaluatorOptions o = Options("attempts3", 3);
  o.task_timeout_s = 0.05;
  o.max_attempts = 2;
  DdsEvaluator eval(o);
  try {
    eval.EvaluateBatch(SphereTasks(1));
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("to 2 distinct"), std::string::npos) << e.what();
  }
}

TEST(DdsEvaluator, BackendServes) {
  EXPECT_TRUE(BackendServes(pb::BACKEND_SIM, pb::OBJECTIVE_EPISODE));
  EXPECT_TRUE(BackendServes(pb::BACKEND_ROBOT, pb::OBJECTIVE_EPISODE));
  EXPECT_FALSE(BackendServes(pb::BACKEND_ANALYTIC, pb::OBJECTIVE_EPISODE));
  EXPECT_TRUE(BackendServes(pb::BACKEND_ANALYTIC, pb::OBJECTIVE_RASTRIGIN));
  EXPECT_FALSE(BackendServes(pb::BACKEND_SIM, pb::OBJECTIVE_SPHERE));
}

// Robot trials (tasks carrying a sim-gate record) go only to robot workers, every other
// episode only to sim workers: a robot worker in the pool never receives a sweep candidate.
TEST(DdsEvaluator, TasksWithASimGateGoOnlyToRobotWorkers) {
  pb::Task sim;
  sim.set_objective(pb::OBJECTIVE_EPISODE);
  pb::Task robot = sim;
  robot.mutable_sim_gate()->set_passed(true);
  EXPECT_TRUE(TaskServedBy(pb::BACKEND_SIM, sim));
  EXPECT_FALSE(TaskServedBy(pb::BACKEND_ROBOT, sim));
  EXPECT_TRUE(TaskServedBy(pb::BACKEND_ROBOT, robot));
  EXPECT_FALSE(TaskServedBy(pb::BACKEND_SIM, robot));
  EXPECT_FALSE(TaskServedBy(pb::BACKEND_ANALYTIC, robot));
  pb::Task analytic;
  analytic.set_objective(pb::OBJECTIVE_SPHERE);
  EXPECT_TRUE(TaskServedBy(pb::BACKEND_ANALYTIC, analytic));
  EXPECT_FALSE(TaskServedBy(pb::BACKEND_ROBOT, analytic));
}

// A robot task's deadline is robot_task_timeout_s, and the warning of a missed one says so (not
// the sim tasks' task_timeout_s).
TEST(DdsEvaluator, AMissedRobotDeadlineIsLoggedWithTheRobotTimeout) {
  auto sink = std::make_shared<spdlog::sinks::ringbuffer_sink_mt>(256);
  WatchSinks().add_sink(sink);
  BlackHole robot("robot-deadline", "robot", pb::BACKEND_ROBOT);
  DdsEvaluatorOptions o = Options("robot-deadline", 1);
  o.task_timeout_s = 30;
  o.robot_task_timeout_s = 0.25;
  DdsEvaluator eval(o);
  pb::Task task;
  task.set_task_id(7);
  task.set_objective(pb::OBJECTIVE_EPISODE);
  task.mutable_sim_gate()->set_passed(true);
  std::string missed;
  std::thread stopper([&] {
    const auto give_up = Clock::now() + std::chrono::seconds(20);
    while (missed.empty() && Clock::now() < give_up) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      for (const std::string& line : sink->last_formatted()) {
        if (line.find("not answered by robot") != std::string::npos) missed = line;
      }
    }
    eval.RequestStop();
  });
  EXPECT_THROW(eval.EvaluateBatch({task}), std::runtime_error);
  stopper.join();
  WatchSinks().remove_sink(sink);
  ASSERT_FALSE(missed.empty()) << "no missed-deadline warning";
  EXPECT_NE(missed.find("within 0.25 s"), std::string::npos) << missed;
  EXPECT_GE(robot.received(), 1u);
}

// After a missed robot deadline the robot worker is backed off by the robot deadline's length
// (robot_task_timeout_s, 0.25 s here), not by the sim tasks' task_timeout_s (30 s here): it is
// probed again within a second, and the warning names the backoff.
TEST(DdsEvaluator, AMissedRobotDeadlineBacksOffByTheRobotTimeout) {
  auto sink = std::make_shared<spdlog::sinks::ringbuffer_sink_mt>(256);
  WatchSinks().add_sink(sink);
  BlackHole robot("robot-backoff", "robot", pb::BACKEND_ROBOT);
  DdsEvaluatorOptions o = Options("robot-backoff", 1);
  o.task_timeout_s = 30;
  o.robot_task_timeout_s = 0.25;
  DdsEvaluator eval(o);
  pb::Task task;
  task.set_task_id(8);
  task.set_objective(pb::OBJECTIVE_EPISODE);
  task.mutable_sim_gate()->set_passed(true);
  std::string missed;
  std::thread stopper([&] {
    // First miss at 0.25 s, backed off 0.25 s, the probe sent about 0.5 s after the start.
    const auto give_up = Clock::now() + std::chrono::seconds(8);
    while (robot.received() < 2 && Clock::now() < give_up) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    for (const std::string& line : sink->last_formatted()) {
      if (missed.empty() && line.find("not answered by robot") != std::string::npos) missed = line;
    }
    eval.RequestStop();
  });
  EXPECT_THROW(eval.EvaluateBatch({task}), std::runtime_error);
  stopper.join();
  WatchSinks().remove_sink(sink);
  EXPECT_GE(robot.received(), 2u) << "the robot worker was not given the task again";
  ASSERT_FALSE(missed.empty()) << "no missed-deadline warning";
  EXPECT_NE(missed.find("backed off 0.25 s"), std::string::npos) << missed;
}

}  // namespace
}  // namespace ramone::coordinator

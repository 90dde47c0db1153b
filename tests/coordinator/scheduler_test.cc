#include "coordinator/scheduler.h"

#include <gtest/gtest.h>

#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace ramone::coordinator {
namespace {

using Clock = WorkerTable::Clock;

constexpr uint64_t kSessionBase = uint64_t{7} << 40;

// Time only moves when a test says so.
struct FakeClock {
  Clock::time_point t{std::chrono::hours(1)};
  void Advance(double s) {
    t += std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
  }
};

// Records what is sent; a worker in `unreachable` has no matched reader, one in `failing` fails.
class FakeSink final : public TaskSink {
 public:
  bool Reachable(const std::string& id) override { return unreachable.count(id) == 0; }
  bool Send(const pb::Task& task) override {
    if (failing.count(task.worker_id()) != 0) return false;
    sent.push_back(task);
    return true;
  }
  // The workers the tasks went to, in order.
  std::vector<std::string> To() const {
    std::vector<std::string> to;
    for (const pb::Task& t : sent) to.push_back(t.worker_id());
    return to;
  }
  std::vector<pb::Task> sent;
  std::set<std::string> unreachable, failing;
};

std::vector<pb::Task> SphereTasks(int n) {
  std::vector<pb::Task> tasks;
  for (int i = 0; i < n; ++i) {
    pb::Task t;
    t.set_task_id(1000 + static_cast<uint64_t>(i));
    t.set_objective(pb::OBJECTIVE_SPHERE);
    t.add_x(i);
    tasks.push_back(t);
  }
  return tasks;
}

WorkerTableOptions QuietTable() {
  WorkerTableOptions o;
  o.worker_timeout_s = 1000;  // nobody falls silent unless a test says so
  o.forget_after_s = 1000;
  return o;
}

class SchedulerTest : public ::testing::Test {
 protected:
  SchedulerTest()
      : table_(QuietTable(), Now(), [](const std::string&) {}),
        scheduler_(Options(), &table_, Now(), kSessionBase) {}
  static SchedulerOptions Options() {
    SchedulerOptions o;
    o.job_id = "job";
    o.task_timeout_s = 30;
    o.robot_task_timeout_s = 900;
    o.max_attempts = 3;
    return o;
  }
  WorkerTable::Now Now() {
    return [this] { return clock_.t; };
  }
  // A live, confirmed worker; `proven`: it has answered before.
  void Join(const std::string& id, uint8_t participant, uint32_t slots = 1, bool proven = true,
            pb::BackendKind backend = pb::BACKEND_ANALYTIC) {
    wire::ParticipantKey key{};
    key[0] = participant;
    ASSERT_EQ(table_.Admit(id, key, [](const wire::ParticipantKey&) { return false; }),
              WorkerTable::Admission::kAccepted);
    pb::WorkerStatus s;
    s.set_worker_id(id);
    s.set_backend(backend);
    s.set_slots(slots);
    table_.Heard(id, s);
    table_.ConfirmReaders(
        [&id](const std::string& which, const wire::ParticipantKey&) { return which == id; });
    if (proven) table_.OnAnswer(id);
  }
  // The worker's answer to a task it was sent: the cost is the task's x[0].
  void Answer(const pb::Task& sent, bool aborted = false) {
    ASSERT_TRUE(scheduler_.Expects(sent.task_id(), sent.worker_id()));
    pb::Result r;
    r.set_task_id(sent.task_id());
    r.set_worker_id(sent.worker_id());
    r.set_job_id(sent.job_id());
    r.set_cost(sent.x(0));
    r.mutable_episode()->set_aborted(aborted);
    scheduler_.Accept(r, [this](const pb::Task& task, uint32_t attempt, pb::Result*) {
      hooked_.emplace_back(task.task_id(), attempt);
    });
  }
  void ExpectResults(const std::vector<pb::Task>& tasks, const std::vector<pb::Result>& results) {
    ASSERT_EQ(results.size(), tasks.size());
    for (size_t i = 0; i < tasks.size(); ++i) {
      EXPECT_EQ(results[i].task_id(), tasks[i].task_id());
      EXPECT_EQ(results[i].cost(), tasks[i].x(0));
    }
  }

  FakeClock clock_;
  WorkerTable table_;
  Scheduler scheduler_;
  FakeSink sink_;
  std::vector<std::pair<uint64_t, uint32_t>> hooked_;  // (task id, attempt) the hook saw
};

TEST_F(SchedulerTest, TasksGoInOrderToTheWorkerWithTheMostFreeCapacity) {
  Join("a", 1, 1);  // 2 tasks in flight at most
  Join("b", 2, 2);  // 4
  const auto tasks = SphereTasks(5);
  scheduler_.StartBatch(tasks);
  scheduler_.Dispatch(&sink_);
  // b (4 free), b (3), a (2 = 2: the first in id order), b (2), a (1 = 1).
  EXPECT_EQ(sink_.To(), (std::vector<std::string>{"b", "b", "a", "b", "a"}));
  EXPECT_EQ(scheduler_.waiting(), 0u);
  for (size_t i = 0; i < sink_.sent.size(); ++i) {
    EXPECT_EQ(sink_.sent[i].task_id(), kSessionBase + 1 + i);  // fresh wire ids
    EXPECT_EQ(sink_.sent[i].job_id(), "job");
    EXPECT_EQ(sink_.sent[i].attempt(), 0u);
  }
  for (auto t = sink_.sent.rbegin(); t != sink_.sent.rend(); ++t) Answer(*t);
  EXPECT_EQ(scheduler_.done(), 5u);
  ExpectResults(tasks, scheduler_.FinishBatch());
  EXPECT_EQ(scheduler_.counts().results, 5u);
  EXPECT_EQ(hooked_.size(), 5u);
  EXPECT_EQ(table_.find("a")->in_flight + table_.find("b")->in_flight, 0u);
}

TEST_F(SchedulerTest, NothingGoesToAWorkerWhoseReaderIsNotMatched) {
  Join("a", 1);
  sink_.unreachable.insert("a");
  const auto tasks = SphereTasks(1);
  scheduler_.StartBatch(tasks);
  scheduler_.Dispatch(&sink_);
  EXPECT_TRUE(sink_.sent.empty());
  EXPECT_EQ(scheduler_.waiting(), 1u);
  sink_.unreachable.clear();
  scheduler_.Dispatch(&sink_);
  EXPECT_EQ(sink_.To(), std::vector<std::string>{"a"});
}

TEST_F(SchedulerTest, AWorkerThatHasNotAnsweredGetsASpeculativeCopyAndTheFirstResultWins) {
  Join("a", 1, 1);                    // proven, 2 free
  Join("b", 2, 1, /*proven=*/false);  // one task until it answers
  const auto tasks = SphereTasks(3);
  scheduler_.StartBatch(tasks);
  scheduler_.Dispatch(&sink_);
  EXPECT_EQ(sink_.To(), (std::vector<std::string>{"a", "a", "b"}));
  EXPECT_EQ(scheduler_.waiting(), 1u);  // task 2 still waits for a proven worker
  scheduler_.Dispatch(&sink_);
  EXPECT_EQ(sink_.sent.size(), 3u);  // a is full, b holds its one task
  Answer(sink_.sent[0]);
  scheduler_.Dispatch(&sink_);
  ASSERT_EQ(sink_.To(), (std::vector<std::string>{"a", "a", "b", "a"}));
  EXPECT_EQ(sink_.sent[3].x(0), 2);
  Answer(sink_.sent[2]);  // b's copy first
  Answer(sink_.sent[3]);  // a's: a duplicate
  Answer(sink_.sent[1]);
  EXPECT_EQ(scheduler_.counts().duplicates, 1u);
  EXPECT_EQ(scheduler_.counts().reassigned, 0u);
  ExpectResults(tasks, scheduler_.FinishBatch());
  EXPECT_TRUE(table_.find("b")->proven());
}

TEST_F(SchedulerTest, AMissedDeadlineBacksTheWorkerOffAndTheTaskGoesToAProvenOne) {
  Join("a", 1);
  Join("b", 2);
  const auto tasks = SphereTasks(1);
  scheduler_.StartBatch(tasks);
  scheduler_.Dispatch(&sink_);
  ASSERT_EQ(sink_.To(), std::vector<std::string>{"a"});
  EXPECT_EQ(scheduler_.NextEvent(), clock_.t + std::chrono::seconds(30));
  clock_.Advance(29);
  scheduler_.ExpireDeadlines();
  EXPECT_EQ(scheduler_.counts().missed, 0u);  // not due yet
  clock_.Advance(1.5);
  scheduler_.ExpireDeadlines();
  EXPECT_EQ(scheduler_.counts().missed, 1u);
  EXPECT_EQ(scheduler_.counts().reassigned, 1u);
  EXPECT_EQ(table_.find("a")->misses, 1u);
  EXPECT_EQ(table_.find("a")->backoff_until, clock_.t + std::chrono::seconds(30));
  scheduler_.Dispatch(&sink_);
  ASSERT_EQ(sink_.To(), (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(sink_.sent[1].attempt(), 1u);
  Answer(sink_.sent[1]);
  Answer(sink_.sent[0]);  // a's late answer
  EXPECT_EQ(scheduler_.counts().duplicates, 1u);
  ExpectResults(tasks, scheduler_.FinishBatch());
  EXPECT_EQ(table_.find("a")->misses, 0u);  // it answered: no more backoff
}

TEST_F(SchedulerTest, ALostWorkersTasksAreAssignedAgain) {
  Join("a", 1, 2);
  const auto tasks = SphereTasks(3);
  scheduler_.StartBatch(tasks);
  scheduler_.Dispatch(&sink_);
  ASSERT_EQ(sink_.sent.size(), 3u);
  Answer(sink_.sent[1]);
  scheduler_.LoseWorker("a", "left");
  EXPECT_EQ(scheduler_.waiting(), 2u);
  EXPECT_EQ(scheduler_.counts().reassigned, 2u);
  EXPECT_EQ(table_.counts().workers_lost, 1u);
  Join("b", 2, 2);
  scheduler_.Dispatch(&sink_);
  ASSERT_EQ(sink_.To(), (std::vector<std::string>{"a", "a", "a", "b", "b"}));
  EXPECT_EQ(sink_.sent[3].x(0), 0);
  EXPECT_EQ(sink_.sent[4].x(0), 2);
  Answer(sink_.sent[3]);
  Answer(sink_.sent[4]);
  ExpectResults(tasks, scheduler_.FinishBatch());
}

TEST_F(SchedulerTest, ASilentWorkerIsLostAndALongGoneOneForgotten) {
  WorkerTableOptions o;
  o.worker_timeout_s = 2;
  o.forget_after_s = 10;
  WorkerTable table(o, Now(), [](const std::string&) {});
  Scheduler scheduler(Options(), &table, Now(), kSessionBase);
  wire::ParticipantKey key{};
  table.Admit("a", key, [](const wire::ParticipantKey&) { return false; });
  pb::WorkerStatus s;
  s.set_backend(pb::BACKEND_ANALYTIC);
  table.Heard("a", s);
  EXPECT_EQ(scheduler.NextEvent(), clock_.t + std::chrono::seconds(2));
  clock_.Advance(2.001);
  scheduler.ExpireWorkers();
  EXPECT_FALSE(table.live("a"));
  EXPECT_EQ(table.counts().workers_lost, 1u);
  EXPECT_EQ(scheduler.NextEvent(), clock_.t + std::chrono::seconds(10));
  clock_.Advance(10.001);
  scheduler.ExpireWorkers();
  EXPECT_EQ(table.size(), 0u);
  EXPECT_EQ(table.counts().forgotten, 1u);
}

TEST_F(SchedulerTest, AFailedSendLosesTheWorkerAndTheTaskWaits) {
  Join("a", 1);
  Join("b", 2);
  sink_.failing.insert("a");
  const auto tasks = SphereTasks(2);
  scheduler_.StartBatch(tasks);
  scheduler_.Dispatch(&sink_);
  EXPECT_FALSE(table_.live("a"));
  EXPECT_EQ(table_.counts().workers_lost, 1u);
  // Task 0 failed at a and waits; task 1 went to b, the only live worker left.
  EXPECT_EQ(sink_.To(), std::vector<std::string>{"b"});
  EXPECT_EQ(sink_.sent[0].x(0), 1);
  EXPECT_EQ(sink_.sent[0].task_id(), kSessionBase + 2);  // the failed send used a wire id
  EXPECT_EQ(scheduler_.waiting(), 1u);
}

TEST_F(SchedulerTest, AnAbortedTrialIsSeenByTheHookAndAssignedAgain) {
  Join("a", 1);
  const auto tasks = SphereTasks(1);
  scheduler_.StartBatch(tasks);
  scheduler_.Dispatch(&sink_);
  Answer(sink_.sent[0], /*aborted=*/true);
  EXPECT_EQ(scheduler_.counts().aborted, 1u);
  EXPECT_EQ(scheduler_.counts().reassigned, 1u);
  EXPECT_EQ(scheduler_.done(), 0u);
  scheduler_.Dispatch(&sink_);
  ASSERT_EQ(sink_.sent.size(), 2u);
  EXPECT_EQ(sink_.sent[1].attempt(), 1u);
  Answer(sink_.sent[1]);
  EXPECT_EQ(hooked_, (std::vector<std::pair<uint64_t, uint32_t>>{{1000, 0}, {1000, 1}}));
  ExpectResults(tasks, scheduler_.FinishBatch());
}

TEST_F(SchedulerTest, UnknownResultsAndLateOnesOfAnEarlierBatchAreCounted) {
  Join("a", 1);
  const auto first = SphereTasks(1);
  scheduler_.StartBatch(first);
  scheduler_.Dispatch(&sink_);
  Answer(sink_.sent[0]);
  scheduler_.FinishBatch();
  const auto second = SphereTasks(1);
  scheduler_.StartBatch(second);
  EXPECT_FALSE(scheduler_.Expects(sink_.sent[0].task_id(), "a"));
  EXPECT_EQ(scheduler_.counts().duplicates, 1u);
  EXPECT_FALSE(scheduler_.Expects(123, "a"));
  scheduler_.Dispatch(&sink_);
  EXPECT_FALSE(scheduler_.Expects(sink_.sent[1].task_id(), "b"));  // not assigned to b
  EXPECT_EQ(scheduler_.counts().unknown, 2u);
}

TEST_F(SchedulerTest, ATaskHeldByMaxAttemptsDistinctWorkersThrows) {
  Join("a", 1, 1, false);
  Join("b", 2, 1, false);
  Join("c", 3, 1, false);
  Join("d", 4, 1, false);
  const auto tasks = SphereTasks(1);
  scheduler_.StartBatch(tasks);
  for (int held = 0; held < 3; ++held) {
    scheduler_.Dispatch(&sink_);
    clock_.Advance(30.001);
    scheduler_.ExpireDeadlines();
  }
  EXPECT_EQ(sink_.To(), (std::vector<std::string>{"a", "b", "c"}));  // never the same one again
  try {
    scheduler_.Dispatch(&sink_);
    FAIL() << "a fourth distinct worker got the task";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("3 times to 3 distinct workers"), std::string::npos)
        << e.what();
  }
}

TEST_F(SchedulerTest, ARobotTrialsDeadlineIsTheRobotTimeout) {
  Join("robot", 1, 1, true, pb::BACKEND_ROBOT);
  pb::Task trial;
  trial.set_task_id(5);
  trial.set_objective(pb::OBJECTIVE_EPISODE);
  trial.mutable_sim_gate()->set_passed(true);
  trial.add_x(0);
  const std::vector<pb::Task> tasks{trial, trial};
  scheduler_.StartBatch(tasks);
  scheduler_.Dispatch(&sink_);
  EXPECT_EQ(sink_.sent.size(), 1u);  // one trial at a time
  EXPECT_EQ(scheduler_.NextEvent(), clock_.t + std::chrono::seconds(900));
  clock_.Advance(900.001);
  scheduler_.ExpireDeadlines();
  EXPECT_EQ(table_.find("robot")->backoff_until, clock_.t + std::chrono::seconds(600));  // capped
}

TEST_F(SchedulerTest, CopiesStillOutWhenTheBatchEndsFreeTheirWorkers) {
  Join("a", 1, 1);
  Join("b", 2, 1, /*proven=*/false);
  const auto tasks = SphereTasks(3);
  scheduler_.StartBatch(tasks);
  scheduler_.Dispatch(&sink_);
  Answer(sink_.sent[0]);
  Answer(sink_.sent[1]);
  scheduler_.Dispatch(&sink_);  // task 2 to a as well
  Answer(sink_.sent[3]);
  EXPECT_EQ(table_.find("b")->in_flight, 1u);
  ExpectResults(tasks, scheduler_.FinishBatch());
  EXPECT_EQ(table_.find("b")->in_flight, 0u);
  EXPECT_FALSE(scheduler_.in_batch());
}

// Results are the tasks' whatever the number of workers and the order of the answers.
TEST_F(SchedulerTest, ResultsDoNotDependOnHowManyWorkersTookPart) {
  for (int n = 1; n <= 4; ++n) Join("w" + std::to_string(n), static_cast<uint8_t>(n), 1);
  const auto tasks = SphereTasks(20);
  scheduler_.StartBatch(tasks);
  while (scheduler_.done() < tasks.size()) {
    const size_t before = sink_.sent.size();
    scheduler_.Dispatch(&sink_);
    ASSERT_GT(sink_.sent.size(), before);
    for (size_t i = sink_.sent.size(); i-- > before;) Answer(sink_.sent[i]);
  }
  ExpectResults(tasks, scheduler_.FinishBatch());
  const std::vector<std::string> to = sink_.To();
  const std::set<std::string> used(to.begin(), to.end());
  EXPECT_EQ(used.size(), 4u);
}

}  // namespace
}  // namespace ramone::coordinator

#include "worker/worker_service.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <mutex>
#include <set>
#include <thread>

#include "proto/dds_channel.h"
#include "proto/dds_waitset.h"
#include "tests/proto/test_domain.h"
#include "worker/analytic_backend.h"

namespace ramone::worker {
namespace {

using Clock = std::chrono::steady_clock;

class ThrowingBackend final : public Backend {
 public:
  pb::BackendKind kind() const override { return pb::BACKEND_ANALYTIC; }
  pb::Result Evaluate(const pb::Task&) override { throw std::runtime_error("boom"); }
};

// A worker in a thread plus the coordinator's endpoints, in one participant.
struct Harness {
  explicit Harness(
      const std::string& job,
      BackendFactory factory = [] { return std::make_unique<AnalyticBackend>(); })
      : participant(wire::testing::TestDomain()),
        status(participant, wire::Channel::kWorkerStatus, wire::JobPartition(job)),
        results(participant, wire::Channel::kResult, wire::WorkerPartitions(job)),
        tasks(participant, wire::Channel::kTask, wire::WorkerPartition(job, "w1")),
        service(participant, Options(job), pb::BACKEND_ANALYTIC, factory),
        thread([this] { service.Run(); }) {}
  ~Harness() {
    service.Shutdown();
    thread.join();
  }
  static WorkerOptions Options(const std::string& job) {
    WorkerOptions o;
    o.job_id = job;
    o.worker_id = "w1";
    o.slots = 2;
    o.version = "test";
    return o;
  }
  template <class Msg>
  std::vector<wire::Received<Msg>> Collect(wire::EnvelopeReader& reader, size_t n,
                                           std::chrono::milliseconds within) {
    wire::Waitset ws(participant);
    ws.Attach(reader.condition(), 0);
    std::vector<wire::Received<Msg>> all;
    const auto until = Clock::now() + within;
    while (all.size() < n && Clock::now() < until) {
      ws.Wait(DDS_MSECS(20));
      for (auto& r : reader.Take<Msg>()) all.push_back(std::move(r));
    }
    return all;
  }
  pb::Task MakeTask(uint64_t id, pb::Objective objective, std::vector<double> x) {
    pb::Task t;
    t.set_task_id(id);
    t.set_job_id(job_of_tasks);
    t.set_worker_id("w1");
    t.set_objective(objective);
    for (double v : x) t.add_x(v);
    return t;
  }

  std::string job_of_tasks;
  wire::Participant participant;
  wire::EnvelopeReader status;
  wire::EnvelopeReader results;
  wire::EnvelopeWriter tasks;
  WorkerService service;
  std::thread thread;
};

TEST(WorkerService, HeartbeatsWithItsSlotsAndBackend) {
  Harness h("hb");
  const auto got = h.Collect<pb::WorkerStatus>(h.status, 2, std::chrono::seconds(3));
  ASSERT_GE(got.size(), 2u);  // repeated heartbeats, not one announcement
  EXPECT_TRUE(got[0].parsed);
  EXPECT_EQ(got[0].worker_id, "w1");
  EXPECT_EQ(got[0].body.job_id(), "hb");
  EXPECT_EQ(got[0].body.backend(), pb::BACKEND_ANALYTIC);
  EXPECT_EQ(got[0].body.slots(), 2u);
  EXPECT_EQ(got[0].body.free_slots(), 2u);
  EXPECT_EQ(got[0].body.version(), "test");
}

TEST(WorkerService, EvaluatesTasksAndReturnsResults) {
  Harness h("eval");
  h.job_of_tasks = "eval";
  h.tasks.Send("w1", 11, "eval", h.MakeTask(11, pb::OBJECTIVE_SPHERE, {3, 4}));
  h.tasks.Send("w1", 12, "eval", h.MakeTask(12, pb::OBJECTIVE_ROSENBROCK, {1, 1, 1}));
  auto got = h.Collect<pb::Result>(h.results, 2, std::chrono::seconds(3));
  ASSERT_EQ(got.size(), 2u);
  std::sort(got.begin(), got.end(), [](auto& a, auto& b) { return a.task_id < b.task_id; });
  EXPECT_EQ(got[0].task_id, 11u);
  EXPECT_EQ(got[0].body.task_id(), 11u);
  EXPECT_EQ(got[0].body.cost(), 25.0);
  EXPECT_EQ(got[0].body.worker_id(), "w1");
  EXPECT_EQ(got[0].body.job_id(), "eval");
  EXPECT_EQ(got[1].body.cost(), 0.0);
  EXPECT_TRUE(got[1].body.error().empty());
  // The count goes up once Send has returned, which may be just after the reader has the result.
  const auto until = Clock::now() + std::chrono::seconds(2);
  while (h.service.tasks_done() < 2u && Clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  EXPECT_EQ(h.service.tasks_done(), 2u);
}

TEST(WorkerService, DropsMalformedAndMisaddressedTasks) {
  Harness h("drop");
  h.job_of_tasks = "drop";
  h.tasks.SendBytes("w1", 1, "drop", std::string("\xff\xff\xff garbage"));
  h.tasks.Send("w1", 2, "other-job", h.MakeTask(2, pb::OBJECTIVE_SPHERE, {1}));
  pb::Task to_other = h.MakeTask(3, pb::OBJECTIVE_SPHERE, {1});
  to_other.set_worker_id("w2");
  h.tasks.Send("w1", 3, "drop", to_other);
  h.tasks.Send("w1", 4, "drop", h.MakeTask(4, pb::OBJECTIVE_SPHERE, {2}));
  const auto got = h.Collect<pb::Result>(h.results, 2, std::chrono::milliseconds(1500));
  ASSERT_EQ(got.size(), 1u);  // only the good one
  EXPECT_EQ(got[0].task_id, 4u);
  EXPECT_EQ(got[0].body.cost(), 4.0);
  EXPECT_EQ(h.service.tasks_dropped(), 3u);
}

TEST(WorkerService, ABackendThatThrowsGivesAnErrorResult) {
  Harness h("throw", [] { return std::make_unique<ThrowingBackend>(); });
  h.job_of_tasks = "throw";
  h.tasks.Send("w1", 5, "throw", h.MakeTask(5, pb::OBJECTIVE_SPHERE, {1}));
  const auto got = h.Collect<pb::Result>(h.results, 1, std::chrono::seconds(3));
  ASSERT_EQ(got.size(), 1u);
  EXPECT_TRUE(std::isinf(got[0].body.cost()));
  EXPECT_NE(got[0].body.error().find("boom"), std::string::npos);
}

TEST(WorkerService, ShutdownDisposesTheStatus) {
  auto h = std::make_unique<Harness>("bye");
  ASSERT_FALSE(h->Collect<pb::WorkerStatus>(h->status, 1, std::chrono::seconds(3)).empty());
  h->service.Shutdown();
  // A heartbeat may still be in flight; the dispose follows it.
  bool disposed = false;
  const auto until = Clock::now() + std::chrono::seconds(3);
  while (!disposed && Clock::now() < until) {
    for (const auto& r : h->Collect<pb::WorkerStatus>(h->status, 1, std::chrono::seconds(1))) {
      if (!r.has_data) {
        disposed = true;
        EXPECT_EQ(r.worker_id, "w1");
      }
    }
  }
  EXPECT_TRUE(disposed);
}

TEST(WorkerService, BuildsEachBackendOnItsSlotThread) {
  wire::Participant p(wire::testing::TestDomain());
  WorkerOptions o;
  o.job_id = "threads";
  o.worker_id = "w";
  o.slots = 3;
  std::mutex mu;
  std::set<std::thread::id> ids;
  {
    WorkerService service(p, o, pb::BACKEND_ANALYTIC, [&] {
      std::lock_guard<std::mutex> lock(mu);
      ids.insert(std::this_thread::get_id());
      return std::make_unique<AnalyticBackend>();
    });
  }
  EXPECT_EQ(ids.size(), 3u);
  EXPECT_EQ(ids.count(std::this_thread::get_id()), 0u);
}

TEST(WorkerService, AFailingBackendFactoryIsReported) {
  wire::Participant p(wire::testing::TestDomain());
  WorkerOptions o;
  o.job_id = "fail";
  o.worker_id = "w";
  o.slots = 2;
  EXPECT_THROW(
      WorkerService(p, o, pb::BACKEND_SIM,
                    []() -> std::unique_ptr<Backend> { throw std::invalid_argument("bad model"); }),
      std::invalid_argument);
}

TEST(WorkerService, RejectsBadOptions) {
  wire::Participant p(wire::testing::TestDomain());
  WorkerOptions o;
  o.worker_id = "bad/id";
  EXPECT_THROW(
      WorkerService(p, o, pb::BACKEND_ANALYTIC, [] { return std::make_unique<AnalyticBackend>(); }),
      std::invalid_argument);
  o.worker_id = "ok";
  o.slots = 0;
  EXPECT_THROW(
      WorkerService(p, o, pb::BACKEND_ANALYTIC, [] { return std::make_unique<AnalyticBackend>(); }),
      std::invalid_argument);
}

}  // namespace
}  // namespace ramone::worker

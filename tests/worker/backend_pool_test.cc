#include "worker/backend_pool.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <future>
#include <set>
#include <stdexcept>
#include <thread>

namespace ramone::worker {
namespace {

// Blocks every evaluation until released; throws for a negative x[0]. Records its thread.
class GateBackend final : public Backend {
 public:
  GateBackend(std::shared_future<void> open, std::atomic<int>* started)
      : open_(std::move(open)), started_(started), owner_(std::this_thread::get_id()) {}
  pb::BackendKind kind() const override { return pb::BACKEND_ANALYTIC; }
  pb::Result Evaluate(const pb::Task& task) override {
    EXPECT_EQ(owner_, std::this_thread::get_id()) << "a backend was used off its own thread";
    ++*started_;
    open_.wait();
    if (task.x(0) < 0) throw std::runtime_error("negative");
    pb::Result r = UnscoredResult(task);
    r.set_cost(task.x(0));
    return r;
  }

 private:
  std::shared_future<void> open_;
  std::atomic<int>* started_;
  std::thread::id owner_;
};

pb::Task Task(std::uint64_t id, double x) {
  pb::Task t;
  t.set_task_id(id);
  t.set_job_id("j");
  t.add_x(x);
  return t;
}

TEST(BackendPool, EvaluatesOnItsThreadsAndStopAbandonsTheQueue) {
  std::promise<void> open;
  std::shared_future<void> gate = open.get_future().share();
  std::atomic<int> started = 0;
  BackendPool pool(2, [&] { return std::make_unique<GateBackend>(gate, &started); });
  EXPECT_EQ(pool.threads(), 2u);
  std::mutex mu;
  std::set<std::uint64_t> done;
  pb::Result thrown;
  for (std::uint64_t id = 1; id <= 5; ++id) {
    pool.Submit(Task(id, id == 2 ? -1.0 : static_cast<double>(id)), [&](pb::Result r) {
      std::lock_guard lock(mu);
      if (!r.error().empty()) thrown = r;
      done.insert(r.task_id());
    });
  }
  while (started < 2) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  // Tasks 1 and 2 run (in submission order), 3..5 wait.
  EXPECT_EQ(pool.taken(), 5u);
  EXPECT_EQ(pool.queued(), 3u);
  std::thread stopper([&] { pool.Stop(); });
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  open.set_value();
  stopper.join();
  // The running two finished and were handed back; the queued ones were abandoned.
  EXPECT_EQ(done, (std::set<std::uint64_t>{1, 2}));
  EXPECT_EQ(thrown.task_id(), 2u);
  EXPECT_EQ(thrown.job_id(), "j");
  EXPECT_TRUE(std::isinf(thrown.cost()));
  EXPECT_EQ(thrown.error(), "backend threw: negative");
  EXPECT_EQ(pool.taken(), 0u);
  pool.Submit(Task(9, 1.0), [&](pb::Result) { FAIL() << "a stopped pool ran a task"; });
}

TEST(BackendPool, RefusesNoThreadsAndAFactoryThatFails) {
  const BackendFactory null = [] { return std::unique_ptr<Backend>(); };
  EXPECT_THROW(BackendPool(0, null), std::invalid_argument);
  EXPECT_THROW(BackendPool(2, null), std::invalid_argument);
  EXPECT_THROW(BackendPool(2, []() -> std::unique_ptr<Backend> { throw std::runtime_error("x"); }),
               std::runtime_error);
}

}  // namespace
}  // namespace ramone::worker

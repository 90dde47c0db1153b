#include "coordinator/local_evaluator.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <set>
#include <stdexcept>
#include <thread>

#include "worker/analytic_backend.h"

namespace ramone::coordinator {
namespace {

// Records which thread used it; fails the test if two threads share an instance.
class ThreadCheckingBackend final : public worker::Backend {
 public:
  explicit ThreadCheckingBackend(std::atomic<int>* created) { ++*created; }
  pb::BackendKind kind() const override { return pb::BACKEND_ANALYTIC; }
  pb::Result Evaluate(const pb::Task& task) override {
    const auto id = std::this_thread::get_id();
    if (owner_ == std::thread::id()) owner_ = id;
    EXPECT_EQ(owner_, id) << "a backend instance was used by two threads";
    if (task.x(0) < 0) throw std::runtime_error("negative");
    pb::Result r = inner_.Evaluate(task);
    return r;
  }

 private:
  std::thread::id owner_;
  worker::AnalyticBackend inner_;
};

std::vector<pb::Task> MakeTasks(int count) {
  std::vector<pb::Task> tasks;
  for (int i = 0; i < count; ++i) {
    pb::Task t;
    t.set_task_id(static_cast<uint64_t>(100 + i));
    t.set_objective(pb::OBJECTIVE_SPHERE);
    t.add_x(i);
    t.add_x(1.0);
    tasks.push_back(t);
  }
  return tasks;
}

TEST(LocalEvaluatorTest, ResultsComeBackInTaskOrder) {
  std::atomic<int> created = 0;
  LocalEvaluator evaluator(3, [&] { return std::make_unique<ThreadCheckingBackend>(&created); });
  EXPECT_EQ(created.load(), 3);
  EXPECT_EQ(evaluator.threads(), 3u);
  for (int round = 0; round < 5; ++round) {
    const auto tasks = MakeTasks(37);
    const auto results = evaluator.EvaluateBatch(tasks);
    ASSERT_EQ(results.size(), tasks.size());
    for (int i = 0; i < 37; ++i) {
      EXPECT_EQ(results[i].task_id(), tasks[i].task_id());
      EXPECT_DOUBLE_EQ(results[i].cost(), i * i + 1.0);
    }
  }
  EXPECT_EQ(created.load(), 3) << "backends must be made once, not per batch";
}

TEST(LocalEvaluatorTest, EmptyBatchAndThrowingBackend) {
  std::atomic<int> created = 0;
  LocalEvaluator evaluator(2, [&] { return std::make_unique<ThreadCheckingBackend>(&created); });
  EXPECT_TRUE(evaluator.EvaluateBatch({}).empty());
  auto tasks = MakeTasks(4);
  tasks[2].set_x(0, -1.0);
  const auto results = evaluator.EvaluateBatch(tasks);
  EXPECT_TRUE(results[0].error().empty());
  EXPECT_FALSE(results[2].error().empty());
  EXPECT_TRUE(std::isinf(results[2].cost()));
  EXPECT_EQ(results[2].task_id(), tasks[2].task_id());
  EXPECT_DOUBLE_EQ(results[3].cost(), 10.0);
}

TEST(LocalEvaluatorTest, RejectsZeroThreadsAndNullFactory) {
  EXPECT_THROW(LocalEvaluator(0, [] { return std::make_unique<worker::AnalyticBackend>(); }),
               std::invalid_argument);
  EXPECT_THROW(LocalEvaluator(2, [] { return std::unique_ptr<worker::Backend>(); }),
               std::invalid_argument);
}

}  // namespace
}  // namespace ramone::coordinator

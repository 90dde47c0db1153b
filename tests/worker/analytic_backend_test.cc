#include "worker/analytic_backend.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace ramone::worker {
namespace {

pb::Task MakeTask(pb::Objective objective, const std::vector<double>& x) {
  pb::Task task;
  task.set_task_id(42);
  task.set_job_id("job");
  task.set_worker_id("w0");
  task.set_objective(objective);
  for (double v : x) task.add_x(v);
  return task;
}

TEST(AnalyticBackendTest, SphereValues) {
  AnalyticBackend backend;
  EXPECT_EQ(backend.kind(), pb::BACKEND_ANALYTIC);
  const pb::Result r = backend.Evaluate(MakeTask(pb::OBJECTIVE_SPHERE, {1.0, -2.0, 3.0}));
  EXPECT_TRUE(r.error().empty());
  EXPECT_DOUBLE_EQ(r.cost(), 14.0);
  EXPECT_EQ(r.task_id(), 42u);
  EXPECT_EQ(r.job_id(), "job");
  EXPECT_EQ(r.worker_id(), "w0");
  EXPECT_GE(r.wall_time(), 0.0);
}

TEST(AnalyticBackendTest, EllipsoidScalesAxesFromOneToMillion) {
  // n = 3: weights 1, 1e3, 1e6.
  EXPECT_DOUBLE_EQ(Ellipsoid(std::vector<double>{1.0, 0.0, 0.0}), 1.0);
  EXPECT_NEAR(Ellipsoid(std::vector<double>{0.0, 1.0, 0.0}), 1e3, 1e-9);
  EXPECT_NEAR(Ellipsoid(std::vector<double>{0.0, 0.0, 1.0}), 1e6, 1e-6);
  // x0 = 1 in 10-D: sum of (1e6)^(i/9).
  double expected = 0.0;
  for (int i = 0; i < 10; ++i) expected += std::pow(10.0, 6.0 * i / 9.0);
  EXPECT_NEAR(Ellipsoid(std::vector<double>(10, 1.0)), expected, 1e-6);
}

TEST(AnalyticBackendTest, RosenbrockMinimumAndKnownValue) {
  EXPECT_DOUBLE_EQ(Rosenbrock(std::vector<double>(4, 1.0)), 0.0);
  // f(0, 0) = 1; f(-1, 1) = 4; f(0,0,0,0) = 3.
  EXPECT_DOUBLE_EQ(Rosenbrock(std::vector<double>{0.0, 0.0}), 1.0);
  EXPECT_DOUBLE_EQ(Rosenbrock(std::vector<double>{-1.0, 1.0}), 4.0);
  EXPECT_DOUBLE_EQ(Rosenbrock(std::vector<double>(4, 0.0)), 3.0);
}

TEST(AnalyticBackendTest, RastriginMinimumAndIntegerPoints) {
  EXPECT_NEAR(Rastrigin(std::vector<double>(5, 0.0)), 0.0, 1e-12);
  // At integers cos(2 pi x) = 1, so f = sum x_i^2.
  EXPECT_NEAR(Rastrigin(std::vector<double>{1.0, -2.0}), 5.0, 1e-9);
  // At x = 0.5: 10 + 0.25 + 10 = 20.25 per coordinate.
  EXPECT_NEAR(Rastrigin(std::vector<double>{0.5}), 20.25, 1e-9);
}

TEST(AnalyticBackendTest, BadTasksReturnErrorAndInfiniteCost) {
  AnalyticBackend backend;
  const pb::Result episode = backend.Evaluate(MakeTask(pb::OBJECTIVE_EPISODE, {1.0}));
  EXPECT_FALSE(episode.error().empty());
  EXPECT_TRUE(std::isinf(episode.cost()));
  const pb::Result empty = backend.Evaluate(MakeTask(pb::OBJECTIVE_SPHERE, {}));
  EXPECT_FALSE(empty.error().empty());
  EXPECT_TRUE(std::isinf(empty.cost()));
  const pb::Result nan = backend.Evaluate(MakeTask(pb::OBJECTIVE_SPHERE, {1.0, std::nan("")}));
  EXPECT_FALSE(nan.error().empty());
  const pb::Result short_rosen = backend.Evaluate(MakeTask(pb::OBJECTIVE_ROSENBROCK, {1.0}));
  EXPECT_FALSE(short_rosen.error().empty());
  EXPECT_EQ(short_rosen.task_id(), 42u);
}

}  // namespace
}  // namespace ramone::worker

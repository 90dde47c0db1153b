#pragma once

#include <span>

#include "proto/task.pb.h"
#include "worker/backend.h"

namespace ramone::worker {

// Analytic test functions for the optimiser and the service, no physics. With
// x in R^n (n >= 1; Rosenbrock needs n >= 2):
//   sphere      f(x) = sum_i x_i^2
//   ellipsoid   f(x) = sum_i (1e6)^(i/(n-1)) x_i^2          (i = 0..n-1; n = 1: x_0^2)
//   rosenbrock  f(x) = sum_{i<n-1} 100 (x_{i+1} - x_i^2)^2 + (1 - x_i)^2
//   rastrigin   f(x) = 10 n + sum_i (x_i^2 - 10 cos(2 pi x_i))
// All have minimum 0 (at 0, or at 1 for Rosenbrock). Evaluate fills cost and
// wall_time and copies the task's ids; an objective it does not know, an empty
// or too short x, or a non-finite x comes back with `error` set and cost +inf.
class AnalyticBackend final : public Backend {
 public:
  pb::BackendKind kind() const override { return pb::BACKEND_ANALYTIC; }
  pb::Result Evaluate(const pb::Task& task) override;
};

// The functions themselves, for tests and benchmarks. Preconditions as above.
double Sphere(std::span<const double> x);
double Ellipsoid(std::span<const double> x);
double Rosenbrock(std::span<const double> x);
double Rastrigin(std::span<const double> x);

}  // namespace ramone::worker

#include "worker/analytic_backend.h"

#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

namespace ramone::worker {

double Sphere(std::span<const double> x) {
  double f = 0.0;
  for (double v : x) f += v * v;
  return f;
}

double Ellipsoid(std::span<const double> x) {
  const std::size_t n = x.size();
  if (n == 1) return x[0] * x[0];
  double f = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    f += std::pow(1e6, static_cast<double>(i) / static_cast<double>(n - 1)) * x[i] * x[i];
  }
  return f;
}

double Rosenbrock(std::span<const double> x) {
  double f = 0.0;
  for (std::size_t i = 0; i + 1 < x.size(); ++i) {
    const double a = x[i + 1] - x[i] * x[i];
    const double b = 1.0 - x[i];
    f += 100.0 * a * a + b * b;
  }
  return f;
}

double Rastrigin(std::span<const double> x) {
  double f = 10.0 * static_cast<double>(x.size());
  for (double v : x) f += v * v - 10.0 * std::cos(2.0 * std::numbers::pi * v);
  return f;
}

pb::Result AnalyticBackend::Evaluate(const pb::Task& task) {
  const auto start = std::chrono::steady_clock::now();
  pb::Result result = UnscoredResult(task);

  const std::span<const double> x(task.x().data(), static_cast<std::size_t>(task.x_size()));
  std::string error;
  if (x.empty()) error = "task.x is empty";
  for (double v : x) {
    if (!std::isfinite(v)) error = "task.x has a non-finite entry";
  }
  if (error.empty()) {
    switch (task.objective()) {
      case pb::OBJECTIVE_SPHERE:
        result.set_cost(Sphere(x));
        break;
      case pb::OBJECTIVE_ELLIPSOID:
        result.set_cost(Ellipsoid(x));
        break;
      case pb::OBJECTIVE_ROSENBROCK:
        if (x.size() < 2) {
          error = "task.x: rosenbrock needs at least 2 dimensions";
        } else {
          result.set_cost(Rosenbrock(x));
        }
        break;
      case pb::OBJECTIVE_RASTRIGIN:
        result.set_cost(Rastrigin(x));
        break;
      default:
        error = "task.objective " + pb::Objective_Name(task.objective()) +
                " is not an analytic objective";
    }
  }
  if (!error.empty()) {
    result.set_error(error);
    result.set_cost(std::numeric_limits<double>::infinity());
  }
  result.set_wall_time(
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  return result;
}

}  // namespace ramone::worker

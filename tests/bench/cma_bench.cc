// ramone-cma-bench: evaluations CMA-ES needs to reach f <= ftarget on an analytic
// function, over K seeds. Prints one JSON object on stdout:
// {function, dim, runs, successes, median_evals, p10_evals, p90_evals, ...}.
// An evaluation count is the index (1-based, over the whole run) of the first
// evaluation with f <= ftarget; percentiles are over the successful runs.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "coordinator/cmaes.h"
#include "worker/analytic_backend.h"

namespace {

double Percentile(std::vector<long> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  // Linear interpolation between order statistics (numpy's default).
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return static_cast<double>(v[lo]) +
         (pos - static_cast<double>(lo)) * static_cast<double>(v[hi] - v[lo]);
}

}  // namespace

int main(int argc, char** argv) {
  using ramone::coordinator::Cmaes;
  using ramone::coordinator::CmaesParams;
  namespace pb = ramone::pb;

  CLI::App app{"CMA-ES convergence benchmark on analytic functions"};
  std::string function = "sphere";
  int dim = 10, seeds = 51, lambda = 0;
  double x0 = 1.0, sigma0 = 1.0, ftarget = 1e-10;
  long max_evals = 0;
  bool active = false;
  std::uint64_t seed_base = 1;
  const std::map<std::string, pb::Objective> objectives = {{"sphere", pb::OBJECTIVE_SPHERE},
                                                           {"ellipsoid", pb::OBJECTIVE_ELLIPSOID},
                                                           {"rosenbrock", pb::OBJECTIVE_ROSENBROCK},
                                                           {"rastrigin", pb::OBJECTIVE_RASTRIGIN}};
  app.add_option("--function", function, "sphere|ellipsoid|rosenbrock|rastrigin")
      ->check(CLI::IsMember({"sphere", "ellipsoid", "rosenbrock", "rastrigin"}));
  app.add_option("--dim", dim, "dimension n")->check(CLI::Range(1, 1000));
  app.add_option("--x0", x0, "initial mean, every coordinate");
  app.add_option("--sigma0", sigma0, "initial step size")->check(CLI::PositiveNumber);
  app.add_option("--ftarget", ftarget, "success: f <= ftarget");
  app.add_option("--seeds", seeds, "number of runs (seeds seed-base ... seed-base + K - 1)")
      ->check(CLI::Range(1, 100000));
  app.add_option("--seed-base", seed_base, "first seed");
  app.add_option("--lambda", lambda, "population size (default 4 + floor(3 ln n))");
  app.add_option("--max-evals", max_evals, "budget per run (default 1e4 n^2)");
  app.add_flag("--active", active, "active CMA (negative recombination weights)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }
  if (function == "rosenbrock" && dim < 2) {
    std::fprintf(stderr, "--dim: rosenbrock needs at least 2\n");
    return 2;
  }
  if (max_evals <= 0) max_evals = 10000L * dim * dim;

  CmaesParams params;
  try {
    params = CmaesParams::Make(dim, lambda, 0, active);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "--lambda: %s\n", e.what());
    return 2;
  }
  ramone::worker::AnalyticBackend backend;
  pb::Task task;
  task.set_objective(objectives.at(function));
  task.mutable_x()->Resize(dim, 0.0);

  std::vector<long> successes;
  for (int k = 0; k < seeds; ++k) {
    Cmaes es(params, Eigen::VectorXd::Constant(dim, x0), sigma0, seed_base + k);
    long hit = -1, evals = 0;
    while (hit < 0 && evals < max_evals) {
      for (const auto& c : es.Ask()) {
        for (int i = 0; i < dim; ++i) task.set_x(i, c.x[i]);
        const double f = backend.Evaluate(task).cost();
        ++evals;
        if (hit < 0 && f <= ftarget) hit = evals;
        es.Tell(c.generation, c.index, f);
      }
    }
    if (hit > 0) successes.push_back(hit);
  }
  std::printf(
      "{\"function\": \"%s\", \"dim\": %d, \"runs\": %d, \"successes\": %zu, "
      "\"median_evals\": %.1f, \"p10_evals\": %.1f, \"p90_evals\": %.1f, \"lambda\": %d, "
      "\"active\": %s, \"x0\": %g, \"sigma0\": %g, \"ftarget\": %g}\n",
      function.c_str(), dim, seeds, successes.size(), Percentile(successes, 0.5),
      Percentile(successes, 0.1), Percentile(successes, 0.9), params.lambda,
      active ? "true" : "false", x0, sigma0, ftarget);
  return 0;
}

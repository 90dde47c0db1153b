// ramone-cma-bench: evaluations CMA-ES needs to reach f <= ftarget on an analytic
// function, over K seeds. Prints one JSON object on stdout:
// {function, dim, runs, successes, median_evals, p10_evals, p90_evals, ...}.
// An evaluation count is the index (1-based, over the whole run) of the first
// evaluation with f <= ftarget; percentiles are over the successful runs.
//
// With --lower/--upper (sphere or ellipsoid) the search is boxed through
// coordinator::SearchSpace (linear coordinates) with --bound-handling transform|reflect|penalty:
// each point is evaluated where the bound handling maps it, CMA-ES is told f plus the penalty (0
// for the others), and success is f - f_box <= ftarget where f_box = f(clip(optimum)) is the
// optimum in the box (exact for these separable functions). The JSON then adds the median condition
// number of C at the end of the runs.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "coordinator/cmaes.h"
#include "coordinator/search_space.h"
#include "proto/field_ranges.h"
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

// A number for JSON: null when there is none (no successful run, an infinite condition).
std::string JsonNumber(double v, const char* format = "%.1f") {
  if (!std::isfinite(v)) return "null";
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

std::string fmt_penalty(double p) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "penalty %g", p);
  return buf;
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
  int mu = 0;
  std::uint64_t seed_base = 1;
  std::vector<double> lower, upper;
  std::string bound_handling = "transform";
  double penalty = 1e4;
  const std::map<std::string, pb::Objective> objectives = {{"sphere", pb::OBJECTIVE_SPHERE},
                                                           {"ellipsoid", pb::OBJECTIVE_ELLIPSOID},
                                                           {"rosenbrock", pb::OBJECTIVE_ROSENBROCK},
                                                           {"rastrigin", pb::OBJECTIVE_RASTRIGIN}};
  CLI::Option* lambda_option = nullptr;
  CLI::Option* mu_option = nullptr;
  CLI::Option* max_evals_option = nullptr;
  CLI::Option* penalty_option = nullptr;
  CLI::Option* bound_handling_option = nullptr;
  app.add_option("--function", function, "sphere|ellipsoid|rosenbrock|rastrigin")
      ->check(CLI::IsMember({"sphere", "ellipsoid", "rosenbrock", "rastrigin"}));
  app.add_option("--dim", dim, "dimension n")->check(CLI::Range(1, 1000));
  app.add_option("--x0", x0, "initial mean, every coordinate");
  app.add_option("--sigma0", sigma0, "initial step size")->check(CLI::PositiveNumber);
  app.add_option("--ftarget", ftarget, "success: f <= ftarget");
  app.add_option("--seeds", seeds, "number of runs (seeds seed-base ... seed-base + K - 1)")
      ->check(CLI::Range(1, 100000));
  app.add_option("--seed-base", seed_base, "first seed");
  lambda_option = app.add_option("--lambda", lambda, "population size (default 4 + floor(3 ln n))");
  max_evals_option = app.add_option("--max-evals", max_evals, "budget per run (default 1e4 n^2)");
  app.add_flag("--active", active, "active CMA (negative recombination weights)");
  mu_option = app.add_option("--mu", mu, "parents (default floor(lambda / 2))");
  app.add_option("--lower", lower, "box lower bounds (one per coordinate, or one for all)");
  app.add_option("--upper", upper, "box upper bounds (one per coordinate, or one for all)");
  bound_handling_option = app.add_option("--bound-handling", bound_handling,
                                         "transform|reflect|penalty (with --lower/--upper)")
                              ->check(CLI::IsMember({"transform", "reflect", "penalty"}));
  penalty_option =
      app.add_option("--penalty", penalty, "bound penalty weight (--bound-handling penalty)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }
  // Every number against its job config field's row of the one range table (NaN and
  // infinities are outside every row); options that would be ignored are refused.
  try {
    using ramone::wire::CheckValue;
    CheckValue("ramone.pb.SearchSpace.initial", x0, "--x0");
    CheckValue("ramone.pb.CmaesConfig.sigma0", sigma0, "--sigma0");
    CheckValue("ramone.pb.StopCriteria.target_cost", ftarget, "--ftarget");
    if (lambda_option->count() > 0) CheckValue("ramone.pb.CmaesConfig.lambda", lambda, "--lambda");
    if (mu_option->count() > 0) CheckValue("ramone.pb.CmaesConfig.mu", mu, "--mu");
    if (max_evals_option->count() > 0) {
      CheckValue("ramone.pb.StopCriteria.max_evaluations", static_cast<double>(max_evals),
                 "--max-evals");
    }
    for (double v : lower) CheckValue("ramone.pb.SearchSpace.lower", v, "--lower");
    for (double v : upper) CheckValue("ramone.pb.SearchSpace.upper", v, "--upper");
    CheckValue("ramone.pb.SearchSpace.bound_penalty", penalty, "--penalty");
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  }
  if (penalty_option->count() > 0 && bound_handling != "penalty") {
    std::fprintf(stderr, "--penalty: only with --bound-handling penalty\n");
    return 2;
  }
  if (bound_handling_option->count() > 0 && lower.empty() && upper.empty()) {
    std::fprintf(stderr, "--bound-handling: only with a box (--lower/--upper)\n");
    return 2;
  }
  if (function == "rosenbrock" && dim < 2) {
    std::fprintf(stderr, "--dim: rosenbrock needs at least 2\n");
    return 2;
  }
  if (max_evals <= 0) max_evals = 10000L * dim * dim;
  const bool boxed = !lower.empty() || !upper.empty();
  std::unique_ptr<ramone::coordinator::SearchSpace> space;
  if (boxed) {
    if (function != "sphere" && function != "ellipsoid") {
      std::fprintf(stderr, "--lower/--upper: only for sphere and ellipsoid\n");
      return 2;
    }
    if (lower.size() == 1) lower.assign(dim, lower[0]);
    if (upper.size() == 1) upper.assign(dim, upper[0]);
    if (static_cast<int>(lower.size()) != dim || static_cast<int>(upper.size()) != dim) {
      std::fprintf(stderr, "--lower/--upper: give one value or one per coordinate\n");
      return 2;
    }
    pb::SearchSpace sc;
    sc.set_transform(pb::TRANSFORM_LINEAR);
    for (int i = 0; i < dim; ++i) {
      sc.add_lower(lower[i]);
      sc.add_upper(upper[i]);
      sc.add_initial(std::min(std::max(x0, lower[i]), upper[i]));
    }
    if (bound_handling == "penalty") {
      sc.set_bound_handling(pb::BOUND_PENALTY);
      sc.set_bound_penalty(penalty);
    } else {
      sc.set_bound_handling(bound_handling == "reflect" ? pb::BOUND_REFLECT : pb::BOUND_TRANSFORM);
    }
    try {
      space = std::make_unique<ramone::coordinator::SearchSpace>(sc);
    } catch (const std::invalid_argument& e) {
      std::fprintf(stderr, "%s\n", e.what());
      return 2;
    }
  }

  CmaesParams params;
  try {
    params = CmaesParams::Make(dim, lambda, mu, active);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "--lambda/--mu: %s\n", e.what());
    return 2;
  }
  ramone::worker::AnalyticBackend backend;
  pb::Task task;
  task.set_objective(objectives.at(function));
  task.mutable_x()->Resize(dim, 0.0);

  // The box optimum of a separable function with its unconstrained optimum at 0.
  double f_box = 0.0;
  if (boxed) {
    for (int i = 0; i < dim; ++i) task.set_x(i, std::min(std::max(0.0, lower[i]), upper[i]));
    f_box = backend.Evaluate(task).cost();
  }
  std::vector<long> successes;
  std::vector<double> conditions;
  for (int k = 0; k < seeds; ++k) {
    Eigen::VectorXd m0 = Eigen::VectorXd::Constant(dim, x0);
    if (boxed) m0 = space->FromBox(space->initial());
    Cmaes es(params, m0, sigma0, seed_base + k);
    long hit = -1, evals = 0;
    while (hit < 0 && evals < max_evals) {
      for (const auto& c : es.Ask()) {
        const Eigen::VectorXd y = boxed ? space->ToNatural(c.x) : c.x;
        for (int i = 0; i < dim; ++i) task.set_x(i, y[i]);
        const double f = backend.Evaluate(task).cost() - f_box;
        ++evals;
        if (hit < 0 && f <= ftarget) hit = evals;
        es.Tell(c.generation, c.index, f + (boxed ? space->Penalty(c.x) : 0.0));
      }
    }
    if (hit > 0) successes.push_back(hit);
    const Eigen::VectorXd d2 = es.eigenvalues_sqrt().array().square();
    conditions.push_back(d2.maxCoeff() / d2.minCoeff());
  }
  std::sort(conditions.begin(), conditions.end());
  const double condition = conditions[conditions.size() / 2];
  std::printf(
      "{\"function\": \"%s\", \"dim\": %d, \"runs\": %d, \"successes\": %zu, "
      "\"median_evals\": %s, \"p10_evals\": %s, \"p90_evals\": %s, \"lambda\": %d, "
      "\"active\": %s, \"mu\": %d, \"x0\": %g, \"sigma0\": %g, \"ftarget\": %g, "
      "\"max_evals\": %ld, \"bounds\": \"%s\", \"median_condition\": %s}\n",
      function.c_str(), dim, seeds, successes.size(),
      JsonNumber(Percentile(successes, 0.5)).c_str(),
      JsonNumber(Percentile(successes, 0.1)).c_str(),
      JsonNumber(Percentile(successes, 0.9)).c_str(), params.lambda, active ? "true" : "false",
      params.mu, x0, sigma0, ftarget, max_evals,
      boxed ? (bound_handling == "penalty" ? fmt_penalty(penalty) : bound_handling).c_str()
            : "none",
      JsonNumber(condition, "%.3g").c_str());
  return 0;
}

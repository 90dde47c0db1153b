#include "coordinator/stop_criteria.h"

#include <algorithm>
#include <cmath>
#include <span>
#include <stdexcept>
#include <vector>

#include "coordinator/median.h"
#include "spdlog/fmt/fmt.h"

namespace ramone::coordinator {
namespace {

// True when the newest 30 % of the last `window` entries is not better than the oldest 30 %.
bool NotImproving(const std::vector<double>& history, std::size_t window) {
  const std::span<const double> last(history.data() + history.size() - window, window);
  const auto part = static_cast<std::size_t>(std::ceil(0.3 * static_cast<double>(window)));
  return Median(last.last(part)) >= Median(last.first(part));
}

}  // namespace

StopSettings StopSettings::Resolve(const pb::StopCriteria& c, int n, double sigma0) {
  StopSettings s;
  s.max_evaluations = 1000LL * n * n;
  s.tol_x = 1e-12 * sigma0;
  if (c.has_max_evaluations()) s.max_evaluations = c.max_evaluations();
  if (c.has_max_generations()) s.max_generations = c.max_generations();
  if (c.has_target_cost()) s.target_cost = c.target_cost();
  if (c.has_tol_fun()) s.tol_fun = c.tol_fun();
  if (c.has_tol_x()) s.tol_x = c.tol_x();
  if (c.has_stagnation()) s.stagnation = c.stagnation();
  if (c.has_max_condition()) s.max_condition = c.max_condition();
  if (s.max_evaluations < 1) throw std::invalid_argument("stop.max_evaluations must be >= 1");
  if (s.max_generations < 0) throw std::invalid_argument("stop.max_generations must be >= 0");
  if (!(s.tol_fun >= 0)) throw std::invalid_argument("stop.tol_fun must be >= 0");
  if (!(s.tol_x >= 0)) throw std::invalid_argument("stop.tol_x must be >= 0");
  if (!(s.max_condition > 1)) throw std::invalid_argument("stop.max_condition must be > 1");
  if (s.target_cost && std::isnan(*s.target_cost)) {
    throw std::invalid_argument("stop.target_cost must not be NaN");
  }
  return s;
}

std::optional<StopReason> CheckStop(const StopSettings& s, const Cmaes& cmaes) {
  const CmaesParams& p = cmaes.params();
  const auto g = static_cast<std::size_t>(cmaes.generation());
  if (s.target_cost && cmaes.best_cost() <= *s.target_cost) {
    return StopReason{"target_cost", fmt::format("best cost {:.6g} <= target {:.6g}",
                                                 cmaes.best_cost(), *s.target_cost)};
  }
  if (cmaes.evaluations() >= s.max_evaluations) {
    return StopReason{"max_evaluations", fmt::format("{} evaluations reached the budget of {}",
                                                     cmaes.evaluations(), s.max_evaluations)};
  }
  if (s.max_generations > 0 && cmaes.generation() >= s.max_generations) {
    return StopReason{"max_generations",
                      fmt::format("{} generations reached the limit", cmaes.generation())};
  }
  // TolFun: flat best-cost history and flat last generation.
  const auto& best = cmaes.best_history();
  const std::size_t tf_window =
      10 + static_cast<std::size_t>(std::ceil(30.0 * p.dim / static_cast<double>(p.lambda)));
  if (g >= tf_window) {
    double lo = *std::min_element(best.end() - tf_window, best.end());
    double hi = *std::max_element(best.end() - tf_window, best.end());
    for (double v : cmaes.last_costs()) {
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
    if (hi - lo < s.tol_fun) {
      return StopReason{
          "tol_fun", fmt::format("cost range {:.3g} over the last {} generations < {:.3g}", hi - lo,
                                 tf_window, s.tol_fun)};
    }
  }
  // TolX: every coordinate's step and path below tol_x.
  const double sigma = cmaes.sigma();
  const double max_sd = sigma * cmaes.covariance().diagonal().cwiseSqrt().maxCoeff();
  const double max_pc = sigma * cmaes.p_c().cwiseAbs().maxCoeff();
  if (g > 0 && max_sd < s.tol_x && max_pc < s.tol_x) {
    return StopReason{
        "tol_x", fmt::format("max sigma*sqrt(C_ii) {:.3g} and sigma*|p_c| {:.3g} < {:.3g}", max_sd,
                             max_pc, s.tol_x)};
  }
  // Stagnation of the best and median histories.
  if (s.stagnation) {
    const auto min_window = static_cast<std::size_t>(120.0 + 30.0 * p.dim / p.lambda);
    const std::size_t window =
        std::min<std::size_t>(std::max(min_window, static_cast<std::size_t>(0.2 * g)), 20000);
    if (g >= window && NotImproving(best, window) && NotImproving(cmaes.median_history(), window)) {
      return StopReason{
          "stagnation",
          fmt::format("no improvement of best and median cost over {} generations", window)};
    }
  }
  const auto& d = cmaes.eigenvalues_sqrt();
  const double cond = (d.maxCoeff() / d.minCoeff()) * (d.maxCoeff() / d.minCoeff());
  if (!(cond <= s.max_condition)) {
    return StopReason{"max_condition",
                      fmt::format("condition number of C {:.3g} > {:.3g}", cond, s.max_condition)};
  }
  return std::nullopt;
}

}  // namespace ramone::coordinator

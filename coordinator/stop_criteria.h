#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "coordinator/cmaes.h"
#include "proto/job.pb.h"

namespace ramone::coordinator {

// Why a run stopped: `name` is the criterion's config field, `reason` says what was seen.
struct StopReason {
  std::string name;
  std::string reason;
};

// Resolved stop criteria (the tutorial's section B.3 terminations plus budgets),
// checked after each told generation, in this order:
//   target_cost      best cost so far <= target_cost
//   max_evaluations  evaluations >= max_evaluations
//   max_generations  generations >= max_generations (0 = unlimited)
//   tol_fun          range of the best costs of the last 10 + ceil(30 n / lambda)
//                    generations and of all costs of the last one < tol_fun
//   tol_x            sigma |p_c|_inf < tol_x and sigma sqrt(C_ii) < tol_x for all i
//   stagnation       over the last max(120 + 30 n / lambda, 20 % of the generations)
//                    generations (at most 20000), the median of the newest 30 % of both
//                    the best and the median costs is not below that of the oldest 30 %
//   max_condition    cond(C) = (max D / min D)^2 > max_condition
struct StopSettings {
  std::int64_t max_evaluations = 0;
  std::int64_t max_generations = 0;
  std::optional<double> target_cost;
  double tol_fun = 1e-12;
  double tol_x = 0;
  bool stagnation = true;
  double max_condition = 1e14;

  // Defaults for dimension n and initial step size sigma0 (see proto StopCriteria),
  // overridden by every set field. Throws std::invalid_argument naming the field
  // (stop.max_evaluations < 1, negative max_generations, tol_fun/tol_x < 0,
  // max_condition <= 1).
  static StopSettings Resolve(const pb::StopCriteria& config, int n, double sigma0);
};

std::optional<StopReason> CheckStop(const StopSettings& settings, const Cmaes& cmaes);

}  // namespace ramone::coordinator

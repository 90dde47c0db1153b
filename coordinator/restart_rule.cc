#include "coordinator/restart_rule.h"

#include <algorithm>
#include <cmath>

#include "control/rng.h"
#include "spdlog/fmt/fmt.h"

namespace ramone::coordinator {
namespace {

// The stop criteria that end a search on its own (not a budget, not the target).
bool LocalStop(const std::string& name) {
  return name == "tol_fun" || name == "tol_x" || name == "stagnation" || name == "max_condition";
}

}  // namespace

pb::RestartConfig ResolveRestart(const pb::RestartConfig& config) {
  pb::RestartConfig r = config;
  if (r.rule() == pb::RESTART_RULE_UNSPECIFIED) r.set_rule(pb::RESTART_NONE);
  if (!pb::RestartRule_IsValid(r.rule())) throw ConfigError("restart.rule is not a known rule");
  if (!r.has_generations()) r.set_generations(5);
  if (!r.has_population_factor()) r.set_population_factor(2.0);
  if (!r.has_max_restarts()) r.set_max_restarts(3);
  if (!r.has_on_stop()) r.set_on_stop(true);
  return r;
}

StageSettings SearchSettings(const StageSettings& stage, const pb::RestartConfig& rule,
                             int restarts) {
  if (restarts == 0) return stage;
  StageSettings s = stage;
  const double scale = std::pow(rule.population_factor(), restarts);
  const int lambda = static_cast<int>(std::floor(stage.params.lambda * scale));
  const int mu = std::clamp(static_cast<int>(std::floor(stage.params.mu * scale)), 1, lambda);
  s.params = CmaesParams::Make(stage.params.dim, lambda, mu, stage.params.active);
  control::Rng rng(stage.seed + 0x9e3779b97f4a7c15ULL * static_cast<std::uint64_t>(restarts));
  s.seed = rng.Next();
  return s;
}

std::int64_t GenerationsBefore(const pb::StageResult& current) {
  return current.restarts_size() == 0 ? 0 : current.restarts().rbegin()->generation();
}

std::int64_t EvaluationsBefore(const pb::StageResult& current) {
  return current.restarts_size() == 0 ? 0 : current.restarts().rbegin()->evaluations();
}

StageSettings RunningSearch(const pb::JobConfig& resolved, int k, const pb::StageResult& current) {
  StageSettings s =
      SearchSettings(StageFor(resolved, k), resolved.restart(), current.restarts_size());
  // A restart is made only while the stage's budgets hold a generation of the new search, so
  // these stay >= 1.
  s.stop.max_evaluations =
      std::max<std::int64_t>(1, s.stop.max_evaluations - EvaluationsBefore(current));
  if (s.stop.max_generations > 0) {
    s.stop.max_generations =
        std::max<std::int64_t>(1, s.stop.max_generations - GenerationsBefore(current));
  }
  return s;
}

std::optional<std::string> RestartReason(const pb::JobConfig& resolved, int k,
                                         const pb::StageResult& current,
                                         std::int64_t search_generations,
                                         const std::optional<StopReason>& stop) {
  const pb::RestartConfig& rule = resolved.restart();
  if (rule.rule() != pb::RESTART_IPOP || current.search_walked()) return std::nullopt;
  if (current.restarts_size() >= rule.max_restarts()) return std::nullopt;
  // Budgets and the target end the stage; a restart is for a search that is stuck.
  if (stop && !LocalStop(stop->name)) return std::nullopt;
  const StageSettings stage = StageFor(resolved, k);
  const StageSettings next = SearchSettings(stage, rule, current.restarts_size() + 1);
  if (stage.stop.max_evaluations - current.evaluations() < next.params.lambda) return std::nullopt;
  if (stage.stop.max_generations > 0 && current.generations() >= stage.stop.max_generations) {
    return std::nullopt;
  }
  if (search_generations >= rule.generations()) {
    return fmt::format("no walking evaluation in the search's first {} generations ({} candidates)",
                       search_generations, current.evaluations() - EvaluationsBefore(current));
  }
  if (stop && rule.on_stop()) {
    return fmt::format("the search stopped by {} ({}) without a walking evaluation", stop->name,
                       stop->reason);
  }
  return std::nullopt;
}

}  // namespace ramone::coordinator

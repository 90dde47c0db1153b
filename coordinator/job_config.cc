#include "coordinator/job_config.h"

#include <google/protobuf/text_format.h>

#include <cmath>
#include <set>

#include "coordinator/scenario.h"
#include "proto/textproto.h"
#include "spdlog/fmt/fmt.h"

namespace ramone::coordinator {
namespace {

const std::vector<double> kPaperSpeeds = {0.4, 0.3, 0.2, 0.1, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0};

pb::StopCriteria ResolvedStop(const StopSettings& s) {
  pb::StopCriteria c;
  c.set_max_evaluations(s.max_evaluations);
  c.set_max_generations(s.max_generations);
  if (s.target_cost) c.set_target_cost(*s.target_cost);
  c.set_tol_fun(s.tol_fun);
  c.set_tol_x(s.tol_x);
  c.set_stagnation(s.stagnation);
  c.set_max_condition(s.max_condition);
  return c;
}

// Merges a stage override over the job's strategy and stop settings.
void Merged(const pb::JobConfig& job, double speed, pb::CmaesConfig* cmaes,
            pb::StopCriteria* stop) {
  *cmaes = job.cmaes();
  *stop = job.stop();
  for (const auto& o : job.speed_overrides()) {
    if (o.speed() == speed) {
      cmaes->MergeFrom(o.cmaes());
      stop->MergeFrom(o.stop());
    }
  }
}

// Strategy and stop settings from merged messages; errors carry `prefix`.
StageSettings Settings(const pb::CmaesConfig& cmaes, const pb::StopCriteria& stop, int n,
                       const std::string& prefix) {
  StageSettings s;
  s.sigma0 = cmaes.has_sigma0() ? cmaes.sigma0() : 0.3;
  if (!(s.sigma0 > 0) || !std::isfinite(s.sigma0)) {
    throw ConfigError(prefix + "cmaes.sigma0 must be finite and > 0");
  }
  if (cmaes.has_lambda() && cmaes.lambda() < 2)
    throw ConfigError(prefix + "cmaes.lambda must be >= 2");
  if (cmaes.has_mu() && cmaes.mu() < 1) throw ConfigError(prefix + "cmaes.mu must be >= 1");
  try {
    s.params = CmaesParams::Make(n, cmaes.lambda(), cmaes.mu(), cmaes.active());
  } catch (const std::invalid_argument& e) {
    throw ConfigError(prefix + e.what());
  }
  try {
    s.stop = StopSettings::Resolve(stop, n, s.sigma0);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(prefix + e.what());
  }
  return s;
}

}  // namespace

pb::JobConfig ParseJobConfig(const std::string& text, const std::string& what) {
  pb::JobConfig config;
  const std::string error = wire::ParseTextproto(text, &config);
  if (!error.empty()) throw ConfigError(what + ": " + error);
  return config;
}

pb::JobConfig LoadJobConfig(const std::string& path) {
  std::string text;
  if (!wire::ReadTextFile(path, &text)) throw ConfigError("--config: cannot read " + path);
  return ParseJobConfig(text, path);
}

pb::JobConfig ResolveJobConfig(const pb::JobConfig& config, const JobDefaults& defaults) {
  pb::JobConfig r = config;
  if (!r.has_job_id()) r.set_job_id("sweep");
  if (r.job_id().empty()) throw ConfigError("job_id must not be empty");
  if (!r.has_seed()) r.set_seed(1);
  if (r.objective() == pb::OBJECTIVE_UNSPECIFIED) r.set_objective(pb::OBJECTIVE_EPISODE);
  const bool episode = r.objective() == pb::OBJECTIVE_EPISODE;

  // Speeds: the paper's order by default; each finite, > 0 and listed once.
  if (r.speeds_size() == 0) {
    for (double v : kPaperSpeeds) r.add_speeds(v);
  }
  std::set<double> seen;
  for (int i = 0; i < r.speeds_size(); ++i) {
    const double v = r.speeds(i);
    if (!std::isfinite(v) || !(v > 0))
      throw ConfigError(fmt::format("speeds[{}] must be finite and > 0", i));
    if (!seen.insert(v).second)
      throw ConfigError(fmt::format("speeds[{}] = {} is listed twice", i, v));
  }
  for (int i = 0; i < r.speed_overrides_size(); ++i) {
    if (!seen.count(r.speed_overrides(i).speed())) {
      throw ConfigError(fmt::format("speed_overrides[{}].speed = {} is not one of speeds", i,
                                    r.speed_overrides(i).speed()));
    }
  }

  // Search box: the gains' defaults for episodes; analytic jobs must give theirs.
  pb::SearchSpace* s = r.mutable_search();
  if (episode) {
    if (s->initial_size() == 0) {
      if (defaults.episode_initial.size() != 4) {
        throw ConfigError("search.initial: no hand-tuned gains known; give the four gains");
      }
      for (double v : defaults.episode_initial) s->add_initial(v);
    }
    if (s->lower_size() == 0)
      for (double v : kDefaultGainLower) s->add_lower(v);
    if (s->upper_size() == 0)
      for (double v : kDefaultGainUpper) s->add_upper(v);
    if (s->initial_size() != 4)
      throw ConfigError("search.initial: the episode objective has 4 gains");
  } else if (s->initial_size() == 0 || s->lower_size() == 0 || s->upper_size() == 0) {
    throw ConfigError(
        "search.initial, search.lower and search.upper are required for analytic objectives");
  }
  if (s->transform() == pb::TRANSFORM_UNSPECIFIED) s->set_transform(pb::TRANSFORM_LOG);
  if (s->bound_handling() == pb::BOUND_HANDLING_UNSPECIFIED) s->set_bound_handling(pb::BOUND_TRANSFORM);
  try {
    SearchSpace check(*s);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(e.what());
  }
  if (!pb::Objective_IsValid(r.objective()))
    throw ConfigError("objective is not a known objective");
  if (r.objective() == pb::OBJECTIVE_ROSENBROCK && s->initial_size() < 2) {
    throw ConfigError("search.initial: rosenbrock needs at least 2 dimensions");
  }

  // Strategy and stop settings of the job, then of every override, written out resolved.
  const int n = s->initial_size();
  // Active CMA (the tutorial's default) for episode jobs unless the config says otherwise.
  if (episode && !r.cmaes().has_active()) r.mutable_cmaes()->set_active(true);
  StageSettings job = Settings(r.cmaes(), r.stop(), n, "");
  r.mutable_cmaes()->set_sigma0(job.sigma0);
  r.mutable_cmaes()->set_lambda(job.params.lambda);
  r.mutable_cmaes()->set_mu(job.params.mu);
  r.mutable_cmaes()->set_active(job.params.active);
  *r.mutable_stop() = ResolvedStop(job.stop);
  for (int i = 0; i < r.speed_overrides_size(); ++i) {
    pb::CmaesConfig c;
    pb::StopCriteria st;
    Merged(r, r.speed_overrides(i).speed(), &c, &st);
    Settings(c, st, n, fmt::format("speed_overrides[{}].", i));
  }

  if (episode) {
    pb::EpisodeConfig e = defaults.episode;
    e.MergeFrom(r.episode());
    *r.mutable_episode() = e;
    pb::ModelParams m = defaults.model;
    m.MergeFrom(r.model());
    if (defaults.check_model) {
      try {
        defaults.check_model(m);
      } catch (const std::invalid_argument& err) {
        throw ConfigError(std::string("model: ") + err.what());
      }
    }
    *r.mutable_model() = m;
  } else if (r.has_model()) {
    throw ConfigError("model: only the episode objective simulates a model");
  }
  if (!r.has_evaluate_initial()) r.set_evaluate_initial(true);
  if (r.has_robustness()) {
    if (!episode) throw ConfigError("robustness: only the episode objective has scenarios");
    *r.mutable_robustness() = ResolveRobustness(r.robustness());
  }
  return r;
}

StageSettings StageFor(const pb::JobConfig& r, int k) {
  const double speed = r.speeds(k);
  pb::CmaesConfig c;
  pb::StopCriteria st;
  Merged(r, speed, &c, &st);
  StageSettings s = Settings(c, st, r.search().initial_size(), "");
  s.speed = speed;
  // Stage seeds: the first xoshiro output of seed + golden ratio * (k + 1).
  Rng rng(r.seed() + 0x9e3779b97f4a7c15ULL * static_cast<std::uint64_t>(k + 1));
  s.seed = rng.Next();
  return s;
}

std::string ToTextproto(const pb::JobConfig& config) {
  std::string out;
  google::protobuf::TextFormat::Printer printer;
  printer.PrintToString(config, &out);
  return out;
}

}  // namespace ramone::coordinator

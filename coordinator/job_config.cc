#include "coordinator/job_config.h"

#include <google/protobuf/text_format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <set>

#include "control/codesign.h"
#include "control/design_objective.h"
#include "control/gains.h"
#include "control/gait_design.h"
#include "control/rng.h"
#include "control/scenario.h"
#include "coordinator/restart_rule.h"
#include "coordinator/robot_validation.h"
#include "proto/textproto.h"
#include "spdlog/fmt/fmt.h"

namespace ramone::coordinator {
namespace {

constexpr double kRobotControlPeriod = 0.001;  // s, standing episodes (robot_validation.cc)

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

// An override's gait design scoring over the job's: set fields win, and its gains replace the
// job's whole (a repeated field would append); start_from_library is the job's alone.
pb::GaitDesignConfig OverGaitDesign(const pb::GaitDesignConfig& job,
                                    const pb::GaitDesignConfig& override) {
  pb::GaitDesignConfig merged = job;
  merged.MergeFrom(override);
  if (override.gains_size() > 0) *merged.mutable_gains() = override.gains();
  merged.clear_start_from_library();
  return merged;
}

// Gait design's scoring defaults (the values the former design tool used).
pb::GaitDesignConfig ResolvedGaitDesign(const pb::GaitDesignConfig& given,
                                        const JobDefaults& defaults) {
  pb::GaitDesignConfig g = given;
  if (g.gains_size() == 0) {
    for (double v : defaults.episode_initial) g.add_gains(v);
  }
  if (!g.has_not_walking_penalty()) g.set_not_walking_penalty(50.0);
  if (!g.has_min_clearance_m()) g.set_min_clearance_m(0.025);
  if (!g.has_clearance_penalty()) g.set_clearance_penalty(1000.0);
  if (!g.has_from_standing()) g.set_from_standing(false);
  g.clear_start_from_library();
  return g;
}

// The default start of a gait design job: DefaultDesign in the unit box (the same point at
// every speed, up to rounding).
std::vector<double> DefaultDesignStart(double speed) {
  return control::DesignToUnit(control::DefaultDesign(speed), speed);
}

// Resolves the gait design sections of `r` (OBJECTIVE_GAIT_DESIGN): the job's scoring, every
// override's merged over it and checked, and start_from_library into per-speed starts.
void ResolveGaitDesignJob(pb::JobConfig* r, const JobDefaults& defaults) {
  const bool from_library = r->gait_design().start_from_library();
  *r->mutable_gait_design() = ResolvedGaitDesign(r->gait_design(), defaults);
  auto check = [](const pb::GaitDesignConfig& g, const std::string& path) {
    try {
      control::ScoringFromProto(g);
    } catch (const std::invalid_argument& e) {
      throw ConfigError(path + e.what());
    }
  };
  check(r->gait_design(), "");
  for (int i = 0; i < r->speed_overrides_size(); ++i) {
    const auto& o = r->speed_overrides(i);
    if (o.has_gait_design()) {
      check(OverGaitDesign(r->gait_design(), o.gait_design()),
            fmt::format("speed_overrides[{}].", i));
    }
  }
  if (!from_library) return;
  if (!defaults.library_design) {
    throw ConfigError("gait_design.start_from_library: no built-in gait library known");
  }
  const pb::SearchSpace& box = r->search();
  for (double v : r->speeds()) {
    const std::optional<pb::GaitDesign> d = defaults.library_design(v);
    if (!d) continue;
    pb::SpeedOverride* o = nullptr;
    for (auto& existing : *r->mutable_speed_overrides()) {
      if (existing.speed() == v) o = &existing;
    }
    if (!o) {
      o = r->add_speed_overrides();
      o->set_speed(v);
    }
    if (o->start_size() > 0) continue;  // the config's own start wins
    const std::vector<double> u = control::DesignToUnit(*d, v);
    for (std::size_t j = 0; j < u.size(); ++j) {
      o->add_start(
          std::clamp(u[j], box.lower(static_cast<int>(j)), box.upper(static_cast<int>(j))));
    }
  }
}

// The controller period of a resolved episode or gait design job: a whole number of the model's
// time step and of every robust time step; where standing episodes run (the robot stage's gate,
// gait design from standing) the robot's 1 ms period must be one too.
void CheckControlPeriods(const pb::JobConfig& r) {
  std::vector<std::pair<double, std::string>> steps;
  if (r.model().has_time_step()) steps.emplace_back(r.model().time_step(), "model.time_step");
  for (int i = 0; i < r.robustness().time_steps_size(); ++i) {
    steps.emplace_back(r.robustness().time_steps(i), fmt::format("robustness.time_steps[{}]", i));
  }
  bool standing = r.has_robot_validation() || r.gait_design().from_standing();
  for (const auto& o : r.speed_overrides()) standing = standing || o.gait_design().from_standing();
  try {
    for (const auto& [h, step] : steps) {
      wire::CheckControlPeriod(r.episode().control_period_s(), h, "episode.control_period_s", step);
      if (standing) {
        wire::CheckControlPeriod(
            kRobotControlPeriod, h,
            "the standing episodes' control period (robot_validation, gait_design.from_standing)",
            step);
      }
    }
  } catch (const wire::RangeError& e) {
    throw ConfigError(e.what());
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

// Speeds: the paper's order by default; each finite, > 0 and listed once; every override's speed
// one of them.
void ResolveSpeeds(pb::JobConfig* r) {
  if (r->speeds_size() == 0) {
    for (double v : kPaperSpeeds) r->add_speeds(v);
  }
  std::set<double> seen;
  for (int i = 0; i < r->speeds_size(); ++i) {
    const double v = r->speeds(i);
    if (!std::isfinite(v) || !(v > 0))
      throw ConfigError(fmt::format("speeds[{}] must be finite and > 0", i));
    if (!seen.insert(v).second)
      throw ConfigError(fmt::format("speeds[{}] = {} is listed twice", i, v));
  }
  for (int i = 0; i < r->speed_overrides_size(); ++i) {
    if (!seen.count(r->speed_overrides(i).speed())) {
      throw ConfigError(fmt::format("speed_overrides[{}].speed = {} is not one of speeds", i,
                                    r->speed_overrides(i).speed()));
    }
  }
}

// An episode job's box: the hand-tuned gains and the gains' default bounds, and one scale per
// co-designed parameter (1 within its default bounds), where the config gives none.
void EpisodeBox(const JobDefaults& defaults, std::size_t design_scales, pb::SearchSpace* s) {
  if (s->initial_size() == 0) {
    if (defaults.episode_initial.size() != static_cast<std::size_t>(control::kGainCount)) {
      throw ConfigError("search.initial: no hand-tuned gains known; give the four gains");
    }
    for (double v : defaults.episode_initial) s->add_initial(v);
    for (std::size_t j = 0; j < design_scales; ++j) s->add_initial(1.0);
  }
  if (s->lower_size() == 0) {
    for (double v : kDefaultGainLower) s->add_lower(v);
    for (std::size_t j = 0; j < design_scales; ++j) s->add_lower(kDefaultScaleLower);
  }
  if (s->upper_size() == 0) {
    for (double v : kDefaultGainUpper) s->add_upper(v);
    for (std::size_t j = 0; j < design_scales; ++j) s->add_upper(kDefaultScaleUpper);
  }
  const int n_episode = static_cast<int>(4 + design_scales);
  if (s->initial_size() != n_episode) {
    throw ConfigError(design_scales > 0
                          ? fmt::format("search.initial: a co-design job has the 4 gains and {} "
                                        "design scales",
                                        design_scales)
                          : std::string("search.initial: the episode objective has 4 gains"));
  }
}

// A gait design job's box: the unit box of control::DesignBoxFor, searched linearly; a candidate
// outside it is evaluated at its projection and told a quadratic penalty.
void DesignBox(pb::JobConfig* r) {
  pb::SearchSpace* s = r->mutable_search();
  if (s->initial_size() == 0) {
    for (double v : DefaultDesignStart(r->speeds(0))) s->add_initial(std::clamp(v, 0.0, 1.0));
  }
  if (s->lower_size() == 0)
    for (int j = 0; j < control::kDesignDim; ++j) s->add_lower(0.0);
  if (s->upper_size() == 0)
    for (int j = 0; j < control::kDesignDim; ++j) s->add_upper(1.0);
  if (s->transform() == pb::TRANSFORM_UNSPECIFIED) s->set_transform(pb::TRANSFORM_LINEAR);
  if (s->bound_handling() == pb::BOUND_HANDLING_UNSPECIFIED) {
    s->set_bound_handling(pb::BOUND_PENALTY);
    if (!s->has_bound_penalty()) s->set_bound_penalty(100.0);
  }
  if (s->initial_size() != control::kDesignDim) {
    throw ConfigError(
        fmt::format("search.initial: a gait design has {} parameters", control::kDesignDim));
  }
  if (!r->cmaes().has_sigma0()) r->mutable_cmaes()->set_sigma0(0.15);
}

// The search box: the gains' defaults for episodes (and a co-design's scales), the unit box for
// gait design; analytic jobs must give theirs. Checked whole, against the gains' limits and the
// objective.
void ResolveSearch(pb::JobConfig* r, const JobDefaults& defaults) {
  const bool episode = r->objective() == pb::OBJECTIVE_EPISODE;
  const bool design = r->objective() == pb::OBJECTIVE_GAIT_DESIGN;
  pb::SearchSpace* s = r->mutable_search();
  // Co-design: the four gains and one scale per named design parameter (control/codesign.h).
  std::size_t design_scales = 0;
  if (r->has_codesign()) {
    if (!episode) throw ConfigError("codesign: only the episode objective co-designs its gait");
    try {
      design_scales = control::CodesignFields(r->codesign()).size();
    } catch (const std::invalid_argument& e) {
      throw ConfigError(e.what());
    }
    // The start push's gain, lean and recovery are searched as scales of the episode's field of
    // the same name (control/codesign.h): with that one off there is nothing to scale.
    const pb::EpisodeConfig& e = r->episode();
    for (const std::string& name : r->codesign().parameters()) {
      if (!control::ScalesAnEpisodeSwitch(name)) continue;
      const auto* f = e.GetDescriptor()->FindFieldByName(name);
      if (!(e.GetReflection()->GetDouble(e, f) > 0.0)) {
        throw ConfigError("codesign.parameters: " + name + " scales the episode's " + name +
                          ", which is off: set episode." + name + " > 0");
      }
    }
  }
  if (episode) {
    EpisodeBox(defaults, design_scales, s);
  } else if (design) {
    DesignBox(r);
  } else if (s->initial_size() == 0 || s->lower_size() == 0 || s->upper_size() == 0) {
    throw ConfigError(
        "search.initial, search.lower and search.upper are required for analytic objectives");
  }
  if (s->transform() == pb::TRANSFORM_UNSPECIFIED) s->set_transform(pb::TRANSFORM_LOG);
  if (s->bound_handling() == pb::BOUND_HANDLING_UNSPECIFIED)
    s->set_bound_handling(pb::BOUND_TRANSFORM);
  try {
    SearchSpace check(*s);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(e.what());
  }
  if (episode) {
    // The gains' own limits (control/gains.h): a box past them would only send tasks that the
    // workers refuse.
    for (int j = 0; j < control::kGainCount; ++j) {
      const control::GainField& g = control::kGainFields[static_cast<std::size_t>(j)];
      if (!(s->upper(j) <= g.max)) {
        throw ConfigError(fmt::format("search.upper[{}] = {} is above the limit of {}, {}", j,
                                      s->upper(j), g.name, g.max));
      }
    }
  }
  if (!pb::Objective_IsValid(r->objective()))
    throw ConfigError("objective is not a known objective");
  if (r->objective() == pb::OBJECTIVE_ROSENBROCK && s->initial_size() < 2) {
    throw ConfigError("search.initial: rosenbrock needs at least 2 dimensions");
  }
}

// Strategy and stop settings of the job, then of every override, written out resolved.
void ResolveStrategy(pb::JobConfig* r, const pb::JobConfig& config) {
  const bool episode = r->objective() == pb::OBJECTIVE_EPISODE;
  const int n = r->search().initial_size();
  // Active CMA (the tutorial's default) for episode jobs unless the config says otherwise.
  if (episode && !r->cmaes().has_active()) r->mutable_cmaes()->set_active(true);
  StageSettings job = Settings(r->cmaes(), r->stop(), n, "");
  r->mutable_cmaes()->set_sigma0(job.sigma0);
  r->mutable_cmaes()->set_lambda(job.params.lambda);
  r->mutable_cmaes()->set_mu(job.params.mu);
  r->mutable_cmaes()->set_active(job.params.active);
  *r->mutable_stop() = ResolvedStop(job.stop);
  for (int i = 0; i < r->speed_overrides_size(); ++i) {
    // An override's lambda without a mu: mu follows that lambda (floor(lambda / 2)) unless the
    // job set mu itself; written into the override, as the job's resolved mu is into the job.
    const pb::CmaesConfig& oc = r->speed_overrides(i).cmaes();
    if (oc.has_lambda() && !oc.has_mu() && !config.cmaes().has_mu()) {
      r->mutable_speed_overrides(i)->mutable_cmaes()->set_mu(CmaesParams::Make(n, oc.lambda()).mu);
    }
    pb::CmaesConfig c;
    pb::StopCriteria st;
    Merged(*r, r->speed_overrides(i).speed(), &c, &st);
    Settings(c, st, n, fmt::format("speed_overrides[{}].", i));
  }
}

// Each override's gait design (the gait design objective's only) and start (the search's
// dimension, inside the box).
void CheckOverrides(const pb::JobConfig& r) {
  const bool design = r.objective() == pb::OBJECTIVE_GAIT_DESIGN;
  const pb::SearchSpace& box = r.search();
  const int n = box.initial_size();
  for (int i = 0; i < r.speed_overrides_size(); ++i) {
    const pb::SpeedOverride& o = r.speed_overrides(i);
    if (!design && o.has_gait_design()) {
      throw ConfigError(fmt::format(
          "speed_overrides[{}].gait_design: only the gait design objective designs gaits", i));
    }
    if (o.start_size() == 0) continue;
    if (o.start_size() != n) {
      throw ConfigError(fmt::format("speed_overrides[{}].start has {} values, the search {}", i,
                                    o.start_size(), n));
    }
    for (int j = 0; j < n; ++j) {
      if (!(o.start(j) >= box.lower(j) && o.start(j) <= box.upper(j))) {
        throw ConfigError(fmt::format(
            "speed_overrides[{}].start[{}] = {} is outside the search box", i, j, o.start(j)));
      }
    }
  }
}

// The episode and the model: the defaults with the config's fields over them, the model checked.
void ResolveEpisodeAndModel(pb::JobConfig* r, const JobDefaults& defaults) {
  pb::EpisodeConfig e = defaults.episode;
  e.MergeFrom(r->episode());
  *r->mutable_episode() = e;
  pb::ModelParams m = defaults.model;
  m.MergeFrom(r->model());
  try {
    wire::CheckModel(m, "model.");
  } catch (const wire::RangeError& err) {
    throw ConfigError(err.what());
  }
  if (defaults.check_model) {
    try {
      defaults.check_model(m);
    } catch (const std::invalid_argument& err) {
      throw ConfigError(std::string("model: ") + err.what());
    }
  }
  *r->mutable_model() = m;
}

// The gait library: a job's own file (its hash recorded, and checked against a gait_library
// given), else the built-in library's hash; neither for an analytic job.
void ResolveGaitLibrary(pb::JobConfig* r, const JobDefaults& defaults) {
  const bool episode = r->objective() == pb::OBJECTIVE_EPISODE;
  const bool design = r->objective() == pb::OBJECTIVE_GAIT_DESIGN;
  if (r->has_gait_library_file() && !(episode || design)) {
    throw ConfigError(
        "gait_library_file: only the episode objective and gait design use a gait library");
  }
  if (r->has_gait_library_file()) {
    // The job's own library: its hash is what the run records and every task is checked by.
    if (r->gait_library_file().empty()) throw ConfigError("gait_library_file must not be empty");
    if (!defaults.library_hash) throw ConfigError("gait_library_file: cannot load gait libraries");
    std::string hash;
    try {
      hash = defaults.library_hash(r->gait_library_file());
    } catch (const std::exception& e) {
      throw ConfigError("gait_library_file: " + r->gait_library_file() + ": " + e.what());
    }
    if (r->has_gait_library() && r->gait_library() != hash) {
      throw ConfigError("gait_library: " + r->gait_library() + " is not the hash of " +
                        r->gait_library_file() + " (" + hash + ")");
    }
    r->set_gait_library(hash);
  } else if (episode || design) {
    if (!r->has_gait_library() && !defaults.gait_library.empty()) {
      r->set_gait_library(defaults.gait_library);
    }
    // Without a library of its own (a checkpoint's check of its config) there is nothing to
    // compare; the resume compares with the build's library itself.
    if (!defaults.gait_library.empty()) CheckGaitLibrary(*r, defaults.gait_library);
  } else if (!design && r->has_model()) {
    throw ConfigError("model: only the episode objective and gait design simulate a model");
  } else if (r->has_gait_library()) {
    throw ConfigError(
        "gait_library: only the episode objective and gait design use a gait library");
  }
}

// Robust evaluation (the episode objective's only) and the robot stage (the robot's own library
// and four gains), resolved.
void ResolveRobustStages(pb::JobConfig* r) {
  const bool episode = r->objective() == pb::OBJECTIVE_EPISODE;
  if (r->has_robustness()) {
    if (!episode) throw ConfigError("robustness: only the episode objective has scenarios");
    try {
      *r->mutable_robustness() = control::ResolveRobustness(r->robustness());
    } catch (const std::invalid_argument& err) {
      throw ConfigError(err.what());
    }
  }
  if (r->has_robot_validation() && (r->has_codesign() || r->has_gait_library_file())) {
    throw ConfigError(
        "robot_validation: the robot stage runs the robot's own gait library and four gains; "
        "run a co-designed or other library there with a job of its own");
  }
  if (r->has_robot_validation()) {
    try {
      *r->mutable_robot_validation() = ResolveRobotValidation(r->robot_validation(), *r);
    } catch (const std::invalid_argument& err) {
      throw ConfigError(err.what());
    }
  }
}

// The restart rule, resolved; the largest population a restart would sample must be a valid
// lambda.
void ResolveRestartRule(pb::JobConfig* r) {
  *r->mutable_restart() = ResolveRestart(r->restart());
  for (int k = 0; k < r->speeds_size() && r->restart().rule() == pb::RESTART_IPOP; ++k) {
    const StageSettings base = StageFor(*r, k);
    const double lambda = base.params.lambda *
                          std::pow(r->restart().population_factor(), r->restart().max_restarts());
    if (lambda > 10000) {
      throw ConfigError(
          fmt::format("restart.max_restarts = {}: at speed {} the last restart would sample {:.0f} "
                      "candidates a generation, more than 10000",
                      r->restart().max_restarts(), r->speeds(k), std::floor(lambda)));
    }
  }
}

}  // namespace

void CheckRanges(const google::protobuf::Message& m, const std::string& path) {
  try {
    wire::CheckRanges(m, path);
  } catch (const wire::RangeError& e) {
    throw ConfigError(e.what());
  }
}

pb::JobConfig ParseJobConfig(const std::string& text, const std::string& what) {
  pb::JobConfig config;
  const std::string error = wire::ParseTextproto(text, &config);
  if (!error.empty()) throw ConfigError(what + ": " + error);
  return config;
}

pb::JobConfig LoadJobConfig(const std::string& path) {
  std::string text;
  try {
    text = wire::ReadInputFile(path);
  } catch (const wire::InputFileError& e) {
    throw ConfigError(std::string("--config: ") + e.what());
  }
  // Comments and blank lines only would also run every default; ask for at least one field.
  if (text.find_first_not_of(" \t\r\n") == std::string::npos) {
    throw ConfigError("--config: " + path + " is empty");
  }
  pb::JobConfig config = ParseJobConfig(text, path);
  if (config.ByteSizeLong() == 0) {
    throw ConfigError("--config: " + path + " sets no field (comments only)");
  }
  return config;
}

pb::JobConfig ResolveJobConfig(const pb::JobConfig& config, const JobDefaults& defaults) {
  CheckRanges(config);
  pb::JobConfig r = config;
  if (!r.has_job_id()) r.set_job_id("sweep");
  if (r.job_id().empty()) throw ConfigError("job_id must not be empty");
  if (!r.has_seed()) r.set_seed(1);
  if (r.objective() == pb::OBJECTIVE_UNSPECIFIED) r.set_objective(pb::OBJECTIVE_EPISODE);
  const bool episode = r.objective() == pb::OBJECTIVE_EPISODE;
  const bool design = r.objective() == pb::OBJECTIVE_GAIT_DESIGN;
  ResolveSpeeds(&r);
  ResolveSearch(&r, defaults);
  ResolveStrategy(&r, config);
  if (design) {
    ResolveGaitDesignJob(&r, defaults);
  } else if (r.has_gait_design()) {
    throw ConfigError("gait_design: only the gait design objective designs gaits");
  }
  CheckOverrides(r);
  if (episode || design) ResolveEpisodeAndModel(&r, defaults);
  ResolveGaitLibrary(&r, defaults);
  if (!r.has_evaluate_initial()) r.set_evaluate_initial(true);
  if (r.stage_start() == pb::STAGE_START_UNSPECIFIED) r.set_stage_start(pb::STAGE_START_NEIGHBOUR);
  if (r.stage_start() == pb::STAGE_START_BETTER && !r.evaluate_initial()) {
    throw ConfigError(
        "stage_start: STAGE_START_BETTER compares with search.initial, which needs "
        "evaluate_initial: true");
  }
  ResolveRobustStages(&r);
  if (r.has_restart()) ResolveRestartRule(&r);
  if (episode || design) CheckControlPeriods(r);
  CheckRanges(r);  // the defaults too
  return r;
}

void CheckGaitLibrary(const pb::JobConfig& r, const std::string& built_in) {
  if (r.objective() != pb::OBJECTIVE_EPISODE && r.objective() != pb::OBJECTIVE_GAIT_DESIGN) return;
  if (!r.has_gait_library() || r.has_gait_library_file()) return;
  if (r.gait_library() != built_in) {
    throw ConfigError("gait_library: the run uses gait library " + r.gait_library() +
                      ", this build's built-in library is " +
                      (built_in.empty() ? std::string("missing") : built_in));
  }
}

pb::GaitDesignConfig StageGaitDesign(const pb::JobConfig& r, double speed) {
  pb::GaitDesignConfig g = r.gait_design();
  for (const auto& o : r.speed_overrides()) {
    if (o.speed() == speed && o.has_gait_design()) g = OverGaitDesign(g, o.gait_design());
  }
  return g;
}

StageSettings StageFor(const pb::JobConfig& r, int k) {
  const double speed = r.speeds(k);
  pb::CmaesConfig c;
  pb::StopCriteria st;
  Merged(r, speed, &c, &st);
  StageSettings s = Settings(c, st, r.search().initial_size(), "");
  s.speed = speed;
  for (const auto& o : r.speed_overrides()) {
    if (o.speed() == speed && o.start_size() > 0)
      s.start.assign(o.start().begin(), o.start().end());
  }
  if (r.objective() == pb::OBJECTIVE_GAIT_DESIGN) s.gait_design = StageGaitDesign(r, speed);
  // Stage seeds: the first xoshiro output of seed + golden ratio * (k + 1).
  control::Rng rng(r.seed() + 0x9e3779b97f4a7c15ULL * static_cast<std::uint64_t>(k + 1));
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

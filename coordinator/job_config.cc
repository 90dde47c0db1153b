#include "coordinator/job_config.h"

#include <google/protobuf/text_format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <set>

#include "control/codesign.h"
#include "control/design_objective.h"
#include "control/gait_design.h"
#include "coordinator/robot_validation.h"
#include "coordinator/scenario.h"
#include "proto/textproto.h"
#include "spdlog/fmt/fmt.h"

namespace ramone::coordinator {
namespace {

const std::vector<double> kPaperSpeeds = {0.4, 0.3, 0.2, 0.1, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0};

constexpr bool kOpen = true;
constexpr double kMaxSpeed = 5.0;      // m/s; RAMone's gaits go to 1 m/s
constexpr double kMaxEpisode = 600.0;  // s, as ramone-episode --duration
constexpr int kMaxDim = 100;           // search dimensions (C is n x n)
constexpr int kMaxSpeeds = 100;
constexpr double kU64Max = 18446744073709551615.0;

// The range of every numeric field of a JobConfig (see job_config.h). One row per field; a
// section validated by its own module goes into kValidatedElsewhere instead.
const FieldRange kFieldRanges[] = {
    {"ramone.pb.JobConfig.seed", 0, kU64Max},
    {"ramone.pb.JobConfig.speeds", 0, kMaxSpeed, kOpen, kMaxSpeeds, "m/s"},
    {"ramone.pb.JobConfig.speed_overrides", 0, 0, false, kMaxSpeeds},  // count only
    {"ramone.pb.SpeedOverride.speed", 0, kMaxSpeed, kOpen, 0, "m/s"},
    {"ramone.pb.SpeedOverride.start", -1e12, 1e12, false, kMaxDim},
    {"ramone.pb.CodesignConfig.parameters", 0, 0, false, control::kDesignDim},  // count only
    {"ramone.pb.GaitDesignConfig.gains", 0, 1e6, false, 4},
    {"ramone.pb.GaitDesignConfig.not_walking_penalty", 0, 1e6},
    {"ramone.pb.GaitDesignConfig.min_clearance_m", 0, 0.5, false, 0, "m"},
    {"ramone.pb.GaitDesignConfig.clearance_penalty", 0, 1e9, false, 0, "per m"},
    {"ramone.pb.SearchSpace.initial", -1e12, 1e12, false, kMaxDim},
    {"ramone.pb.SearchSpace.lower", -1e12, 1e12, false, kMaxDim},
    {"ramone.pb.SearchSpace.upper", -1e12, 1e12, false, kMaxDim},
    {"ramone.pb.SearchSpace.bound_penalty", 0, 1e12},
    {"ramone.pb.CmaesConfig.lambda", 2, 10000},
    {"ramone.pb.CmaesConfig.mu", 1, 10000},
    {"ramone.pb.CmaesConfig.sigma0", 0, 1e6, kOpen},
    {"ramone.pb.StopCriteria.max_evaluations", 1, 1e10},
    {"ramone.pb.StopCriteria.max_generations", 0, 1e9},
    {"ramone.pb.StopCriteria.target_cost", -1e300, 1e300},
    {"ramone.pb.StopCriteria.tol_fun", 0, 1e12},
    {"ramone.pb.StopCriteria.tol_x", 0, 1e12},
    {"ramone.pb.StopCriteria.max_condition", 1, 1e300, kOpen},
    {"ramone.pb.EpisodeConfig.duration_s", 0, kMaxEpisode, kOpen, 0, "s"},
    {"ramone.pb.EpisodeConfig.stall_time_s", 0, kMaxEpisode, kOpen, 0, "s"},
    {"ramone.pb.EpisodeConfig.min_distance_m", 0, 100, kOpen, 0, "m"},
    {"ramone.pb.EpisodeConfig.speed_tolerance", 0, 10, kOpen},
    {"ramone.pb.EpisodeConfig.min_steps", 1, 10000},
    {"ramone.pb.EpisodeConfig.min_hip_height_m", 0, 2, kOpen, 0, "m"},
    {"ramone.pb.EpisodeConfig.max_pitch_rad", 0, 3.14159265358979, kOpen, 0, "rad"},
    {"ramone.pb.EpisodeConfig.control_period_s", 0, 1, kOpen, 0, "s"},
    {"ramone.pb.EpisodeConfig.start_push", 0, 5, false, 0, "rad"},
    {"ramone.pb.EpisodeConfig.start_push_phase", 0, 1, kOpen},
    {"ramone.pb.EpisodeConfig.start_push_max_speed", 0, 2, false, 0, "m/s"},
    {"ramone.pb.RobotValidationConfig.trials", 1, 100},
    {"ramone.pb.RobotValidationConfig.duration_s", 0, kMaxEpisode, kOpen, 0, "s"},
    {"ramone.pb.RobotValidationConfig.task_timeout_s", 0, 86400, kOpen, 0, "s"},
    {"ramone.pb.RobotValidationConfig.gate_scenarios", 0, 4096},
    {"ramone.pb.RobotValidationConfig.gate_min_walking", 0, 1},
};

// Message types whose own module checks them (by full name); CheckRanges does not descend.
// The model: sim's own validation, through JobDefaults::check_model, on the resolved model.
// ModelParams: sim (check_model); RobustnessConfig: coordinator/scenario (ResolveRobustness).
const char* const kValidatedElsewhere[] = {"ramone.pb.ModelParams", "ramone.pb.RobustnessConfig"};

bool ValidatedElsewhere(const google::protobuf::Descriptor* d) {
  for (const char* name : kValidatedElsewhere) {
    if (d->full_name() == name) return true;
  }
  return false;
}

bool IsNumeric(const google::protobuf::FieldDescriptor* f) {
  using FD = google::protobuf::FieldDescriptor;
  switch (f->cpp_type()) {
    case FD::CPPTYPE_INT32:
    case FD::CPPTYPE_INT64:
    case FD::CPPTYPE_UINT32:
    case FD::CPPTYPE_UINT64:
    case FD::CPPTYPE_DOUBLE:
    case FD::CPPTYPE_FLOAT:
      return true;
    default:
      return false;
  }
}

// The value of a numeric field (element `i` of a repeated one) as a double, and as text.
double NumberOf(const google::protobuf::Message& m, const google::protobuf::FieldDescriptor* f,
                int i, std::string* text) {
  using FD = google::protobuf::FieldDescriptor;
  const auto* r = m.GetReflection();
  const bool rep = f->is_repeated();
  switch (f->cpp_type()) {
    case FD::CPPTYPE_INT32: {
      const auto v = rep ? r->GetRepeatedInt32(m, f, i) : r->GetInt32(m, f);
      *text = std::to_string(v);
      return v;
    }
    case FD::CPPTYPE_INT64: {
      const auto v = rep ? r->GetRepeatedInt64(m, f, i) : r->GetInt64(m, f);
      *text = std::to_string(v);
      return static_cast<double>(v);
    }
    case FD::CPPTYPE_UINT32: {
      const auto v = rep ? r->GetRepeatedUInt32(m, f, i) : r->GetUInt32(m, f);
      *text = std::to_string(v);
      return v;
    }
    case FD::CPPTYPE_UINT64: {
      const auto v = rep ? r->GetRepeatedUInt64(m, f, i) : r->GetUInt64(m, f);
      *text = std::to_string(v);
      return static_cast<double>(v);
    }
    case FD::CPPTYPE_FLOAT: {
      const double v = rep ? r->GetRepeatedFloat(m, f, i) : r->GetFloat(m, f);
      *text = fmt::format("{}", v);
      return v;
    }
    default: {
      const double v = rep ? r->GetRepeatedDouble(m, f, i) : r->GetDouble(m, f);
      *text = fmt::format("{}", v);
      return v;
    }
  }
}

std::string Interval(const FieldRange& r) {
  return fmt::format("{}{:g}, {:g}]{}{}", r.lo_open ? "(" : "[", r.lo, r.hi, *r.unit ? " " : "",
                     r.unit);
}

void CheckNumber(const google::protobuf::Message& m, const google::protobuf::FieldDescriptor* f,
                 int i, const FieldRange& range, const std::string& name) {
  std::string text;
  const double v = NumberOf(m, f, i, &text);
  const bool above_lo = range.lo_open ? v > range.lo : v >= range.lo;
  if (!(above_lo && v <= range.hi)) {
    throw ConfigError(fmt::format("{} = {} is outside {}", name, text, Interval(range)));
  }
}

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

const FieldRange* FindFieldRange(const std::string& full_name) {
  for (const FieldRange& r : kFieldRanges) {
    if (full_name == r.field) return &r;
  }
  return nullptr;
}

void CheckRanges(const google::protobuf::Message& m, const std::string& path) {
  using FD = google::protobuf::FieldDescriptor;
  const auto* reflection = m.GetReflection();
  std::vector<const FD*> fields;
  reflection->ListFields(m, &fields);
  for (const FD* f : fields) {
    const std::string name = path + f->name();
    const FieldRange* range = FindFieldRange(f->full_name());
    const int count = f->is_repeated() ? reflection->FieldSize(m, f) : 1;
    if (f->is_repeated()) {
      const int limit = range && range->max_count > 0 ? range->max_count : 1;
      if (count > limit) {
        throw ConfigError(fmt::format("{} has {} entries, at most {} allowed", name, count, limit));
      }
    }
    for (int i = 0; i < count; ++i) {
      const std::string at = f->is_repeated() ? fmt::format("{}[{}]", name, i) : name;
      if (f->cpp_type() == FD::CPPTYPE_MESSAGE) {
        const auto& sub = f->is_repeated() ? reflection->GetRepeatedMessage(m, f, i)
                                           : reflection->GetMessage(m, f);
        if (!ValidatedElsewhere(f->message_type())) CheckRanges(sub, at + ".");
      } else if (f->cpp_type() == FD::CPPTYPE_ENUM) {
        const int v = f->is_repeated() ? reflection->GetRepeatedEnumValue(m, f, i)
                                       : reflection->GetEnumValue(m, f);
        if (f->enum_type()->FindValueByNumber(v) == nullptr) {
          throw ConfigError(
              fmt::format("{} = {} is not a value of {}", at, v, f->enum_type()->name()));
        }
      } else if (IsNumeric(f) && range != nullptr) {
        // A field without a row is a gap job_config_test reports (FieldsWithoutRange).
        CheckNumber(m, f, i, *range, at);
      }
    }
  }
}

std::vector<std::string> FieldsWithoutRange(const google::protobuf::Descriptor* type) {
  std::vector<std::string> missing;
  std::set<const google::protobuf::Descriptor*> seen;
  std::vector<const google::protobuf::Descriptor*> todo = {type};
  while (!todo.empty()) {
    const auto* d = todo.back();
    todo.pop_back();
    if (!seen.insert(d).second || ValidatedElsewhere(d)) continue;
    for (int i = 0; i < d->field_count(); ++i) {
      const auto* f = d->field(i);
      if (f->message_type() != nullptr) {
        todo.push_back(f->message_type());
      } else if (IsNumeric(f) && FindFieldRange(f->full_name()) == nullptr) {
        missing.push_back(f->full_name());
      }
    }
  }
  return missing;
}

pb::JobConfig ParseJobConfig(const std::string& text, const std::string& what) {
  pb::JobConfig config;
  const std::string error = wire::ParseTextproto(text, &config);
  if (!error.empty()) throw ConfigError(what + ": " + error);
  return config;
}

pb::JobConfig LoadJobConfig(const std::string& path) {
  std::string text;
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw ConfigError("--config: " + path + " is a directory, not a job config");
  }
  if (!wire::ReadTextFile(path, &text)) throw ConfigError("--config: cannot read " + path);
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
  // Co-design: the four gains and one scale per named design parameter (control/codesign.h).
  std::size_t design_scales = 0;
  if (r.has_codesign()) {
    if (!episode) throw ConfigError("codesign: only the episode objective co-designs its gait");
    try {
      design_scales = control::CodesignFields(r.codesign()).size();
    } catch (const std::invalid_argument& e) {
      throw ConfigError(e.what());
    }
  }
  if (episode) {
    if (s->initial_size() == 0) {
      if (defaults.episode_initial.size() != 4) {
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
  } else if (design) {
    // The unit box of control::DesignBoxFor, searched linearly; a candidate outside it is
    // evaluated at its projection and told a quadratic penalty.
    if (s->initial_size() == 0) {
      for (double v : DefaultDesignStart(r.speeds(0))) s->add_initial(std::clamp(v, 0.0, 1.0));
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
    if (!r.cmaes().has_sigma0()) r.mutable_cmaes()->set_sigma0(0.15);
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
  if (design) {
    ResolveGaitDesignJob(&r, defaults);
  } else if (r.has_gait_design()) {
    throw ConfigError("gait_design: only the gait design objective designs gaits");
  }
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
      if (!(o.start(j) >= s->lower(j) && o.start(j) <= s->upper(j))) {
        throw ConfigError(fmt::format(
            "speed_overrides[{}].start[{}] = {} is outside the search box", i, j, o.start(j)));
      }
    }
  }

  if (episode || design) {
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
  }
  if (r.has_gait_library_file() && !(episode || design)) {
    throw ConfigError(
        "gait_library_file: only the episode objective and gait design use a gait library");
  }
  if (r.has_gait_library_file()) {
    // The job's own library: its hash is what the run records and every task is checked by.
    if (r.gait_library_file().empty()) throw ConfigError("gait_library_file must not be empty");
    if (!defaults.library_hash) throw ConfigError("gait_library_file: cannot load gait libraries");
    std::string hash;
    try {
      hash = defaults.library_hash(r.gait_library_file());
    } catch (const std::exception& e) {
      throw ConfigError("gait_library_file: " + r.gait_library_file() + ": " + e.what());
    }
    if (r.has_gait_library() && r.gait_library() != hash) {
      throw ConfigError("gait_library: " + r.gait_library() + " is not the hash of " +
                        r.gait_library_file() + " (" + hash + ")");
    }
    r.set_gait_library(hash);
  } else if (episode || design) {
    if (!r.has_gait_library() && !defaults.gait_library.empty()) {
      r.set_gait_library(defaults.gait_library);
    }
    // Without a library of its own (a checkpoint's check of its config) there is nothing to
    // compare; the resume compares with the build's library itself.
    if (!defaults.gait_library.empty()) CheckGaitLibrary(r, defaults.gait_library);
  } else if (!design && r.has_model()) {
    throw ConfigError("model: only the episode objective and gait design simulate a model");
  } else if (r.has_gait_library()) {
    throw ConfigError(
        "gait_library: only the episode objective and gait design use a gait library");
  }
  if (!r.has_evaluate_initial()) r.set_evaluate_initial(true);
  if (r.stage_start() == pb::STAGE_START_UNSPECIFIED) r.set_stage_start(pb::STAGE_START_NEIGHBOUR);
  if (r.stage_start() == pb::STAGE_START_BETTER && !r.evaluate_initial()) {
    throw ConfigError(
        "stage_start: STAGE_START_BETTER compares with search.initial, which needs "
        "evaluate_initial: true");
  }
  if (r.has_robustness()) {
    if (!episode) throw ConfigError("robustness: only the episode objective has scenarios");
    *r.mutable_robustness() = ResolveRobustness(r.robustness());
  }
  if (r.has_robot_validation() && (r.has_codesign() || r.has_gait_library_file())) {
    throw ConfigError(
        "robot_validation: the robot stage runs the robot's own gait library and four gains; "
        "run a co-designed or other library there with a job of its own");
  }
  if (r.has_robot_validation()) {
    try {
      *r.mutable_robot_validation() = ResolveRobotValidation(r.robot_validation(), r);
    } catch (const std::invalid_argument& err) {
      throw ConfigError(err.what());
    }
  }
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

#include "proto/field_ranges.h"

#include <algorithm>
#include <cmath>
#include <set>

#include "spdlog/fmt/fmt.h"

namespace ramone::wire {
namespace {

constexpr bool kOpen = true;
constexpr double kPi = 3.14159265358979;
constexpr double kU64Max = 18446744073709551615.0;
constexpr double kU32Max = 4294967295.0;

// Desired speeds, m/s: the gait library spans 0.1-1.0 m/s; a little either side is reachable by
// its nearest gait, beyond that every episode falls.
constexpr double kSpeedLo = 0.05, kSpeedHi = 1.5;
// The model's time step, s: the physics tests (tests/sim/simulation_test.cc, energy
// conservation and its first-order error in the step) are run at both ends and hold there. The
// default 0.5 ms is the largest step they establish (the error is first order in the step, so
// it only grows above); below 0.1 ms an episode costs over 5x the default step's time.
constexpr double kStepLo = 1e-4, kStepHi = 5e-4;
constexpr double kMaxEpisode = 600.0;  // s, an episode's length (and ramone-episode --duration)
constexpr int kMaxDim = 100;           // search dimensions (C is n x n)
constexpr int kMaxSpeeds = 100;
constexpr double kMaxGain = 1e4;  // any gain (per gain: control::kGainFields' limits)

// One row per numeric field (see field_ranges.h). Model: SI units as in proto/model.proto;
// the bounds keep a model physical (positive masses, lengths and inertias a few times RAMone's
// at most, a stable step) rather than tight around RAMone.
const FieldRange kFieldRanges[] = {
    // The job (coordinator/job_config.h).
    {"ramone.pb.JobConfig.seed", 0, kU64Max},
    {"ramone.pb.JobConfig.speeds", kSpeedLo, kSpeedHi, false, kMaxSpeeds, "m/s"},
    {"ramone.pb.JobConfig.speed_overrides", 0, 0, false, kMaxSpeeds},  // count only
    {"ramone.pb.SpeedOverride.speed", kSpeedLo, kSpeedHi, false, 0, "m/s"},
    {"ramone.pb.SpeedOverride.start", -1e12, 1e12, false, kMaxDim},
    {"ramone.pb.CodesignConfig.parameters", 0, 0, false, 14},  // count only: pb.GaitDesign's 14
    {"ramone.pb.GaitDesignConfig.gains", 0, kMaxGain, false, 4},
    {"ramone.pb.GaitDesignConfig.not_walking_penalty", 0, 1e6},
    {"ramone.pb.GaitDesignConfig.min_clearance_m", 0, 0.5, false, 0, "m"},
    {"ramone.pb.GaitDesignConfig.clearance_penalty", 0, 1e9, false, 0, "per m"},
    {"ramone.pb.SearchSpace.initial", -1e12, 1e12, false, kMaxDim},
    {"ramone.pb.SearchSpace.lower", -1e12, 1e12, false, kMaxDim},
    {"ramone.pb.SearchSpace.upper", -1e12, 1e12, false, kMaxDim},
    {"ramone.pb.SearchSpace.bound_penalty", 0, 1e12},
    {"ramone.pb.SearchSpace.step_scale", 0, 10, kOpen, kMaxDim},
    {"ramone.pb.CmaesConfig.lambda", 2, 10000},
    {"ramone.pb.CmaesConfig.mu", 1, 10000},
    {"ramone.pb.CmaesConfig.sigma0", 0, 1e6, kOpen},
    {"ramone.pb.StopCriteria.max_evaluations", 1, 1e10},
    {"ramone.pb.StopCriteria.max_generations", 0, 1e9},
    {"ramone.pb.StopCriteria.target_cost", -1e300, 1e300},
    {"ramone.pb.StopCriteria.tol_fun", 0, 1e12},
    {"ramone.pb.StopCriteria.tol_x", 0, 1e12},
    {"ramone.pb.StopCriteria.max_condition", 1, 1e300, kOpen},
    {"ramone.pb.RestartConfig.generations", 1, 1e6},
    {"ramone.pb.RestartConfig.population_factor", 1, 100},
    {"ramone.pb.RestartConfig.max_restarts", 0, 100},
    {"ramone.pb.RobotValidationConfig.trials", 1, 100},
    {"ramone.pb.RobotValidationConfig.duration_s", 0, kMaxEpisode, kOpen, 0, "s"},
    {"ramone.pb.RobotValidationConfig.task_timeout_s", 0, 86400, kOpen, 0, "s"},
    {"ramone.pb.RobotValidationConfig.gate_scenarios", 0, 4096},
    {"ramone.pb.RobotValidationConfig.gate_min_walking", 0, 1},

    // The episode (control/episode_params.h).
    {"ramone.pb.EpisodeConfig.duration_s", 0, kMaxEpisode, kOpen, 0, "s"},
    {"ramone.pb.EpisodeConfig.stall_time_s", 0, kMaxEpisode, kOpen, 0, "s"},
    {"ramone.pb.EpisodeConfig.min_distance_m", 0, 100, kOpen, 0, "m"},
    {"ramone.pb.EpisodeConfig.speed_tolerance", 0, 10, kOpen},
    {"ramone.pb.EpisodeConfig.min_steps", 1, 10000},
    {"ramone.pb.EpisodeConfig.min_hip_height_m", 0, 2, kOpen, 0, "m"},
    {"ramone.pb.EpisodeConfig.max_pitch_rad", 0, kPi, kOpen, 0, "rad"},
    // 0: one model time step; else a whole number of model steps besides (CheckControlPeriod).
    {"ramone.pb.EpisodeConfig.control_period_s", 0, 0.1, false, 0, "s"},
    {"ramone.pb.EpisodeConfig.start_push", 0, 5, false, 0, "rad"},
    {"ramone.pb.EpisodeConfig.start_lean", 0, 2, false, 0, "rad"},
    {"ramone.pb.EpisodeConfig.step_recovery", 0, 2, false, 0, ""},
    {"ramone.pb.EpisodeConfig.start_push_phase", 0, 1, kOpen},
    {"ramone.pb.EpisodeConfig.start_push_max_speed", 0, 2, false, 0, "m/s"},
    {"ramone.pb.EpisodeConfig.foot_placement_max_speed", 0, kSpeedHi, false, 0, "m/s"},
    {"ramone.pb.EpisodeConfig.restart_max_speed", 0, kSpeedHi, false, 0, "m/s"},

    // The model (sim/model_params.h).
    {"ramone.pb.ModelParams.main_body_mass", 0, 100, kOpen, 0, "kg"},
    {"ramone.pb.ModelParams.main_body_inertia", 0, 10, kOpen, 0, "kg m^2"},
    {"ramone.pb.ModelParams.main_body_com_above_hip", 0, 1, false, 0, "m"},
    {"ramone.pb.ModelParams.thigh_length", 0, 1, kOpen, 0, "m"},
    {"ramone.pb.ModelParams.thigh_mass", 0, 50, kOpen, 0, "kg"},
    {"ramone.pb.ModelParams.thigh_inertia", 0, 10, kOpen, 0, "kg m^2"},
    {"ramone.pb.ModelParams.thigh_com_below_hip", 0, 1, false, 0, "m"},
    {"ramone.pb.ModelParams.shank_length", 0, 1, kOpen, 0, "m"},
    {"ramone.pb.ModelParams.shank_mass", 0, 50, kOpen, 0, "kg"},
    {"ramone.pb.ModelParams.shank_inertia", 0, 10, kOpen, 0, "kg m^2"},
    {"ramone.pb.ModelParams.shank_com_below_knee", 0, 1, false, 0, "m"},
    {"ramone.pb.ModelParams.foot_radius", 0, 0.2, kOpen, 0, "m"},
    {"ramone.pb.ModelParams.hip_min", -kPi, kPi, false, 0, "rad"},
    {"ramone.pb.ModelParams.hip_max", -kPi, kPi, false, 0, "rad"},
    {"ramone.pb.ModelParams.knee_min", -kPi, kPi, false, 0, "rad"},
    {"ramone.pb.ModelParams.knee_max", -kPi, kPi, false, 0, "rad"},
    {"ramone.pb.ModelParams.gravity", 0, 100, false, 0, "m/s^2"},
    {"ramone.pb.ModelParams.time_step", kStepLo, kStepHi, false, 0, "s"},
    {"ramone.pb.ModelParams.ground_stiffness", 0, 1e8, kOpen, 0, "N/m"},
    {"ramone.pb.ModelParams.ground_damping", 0, 1e6, false, 0, "N s/m"},
    {"ramone.pb.ModelParams.friction", 0, 10},
    {"ramone.pb.ActuatorParams.spring_stiffness", 0, 1e5, kOpen, 0, "N m/rad"},
    {"ramone.pb.ActuatorParams.spring_damping", 0, 1e4, false, 0, "N m s/rad"},
    {"ramone.pb.ActuatorParams.motor_inertia", 0, 100, kOpen, 0, "kg m^2"},
    {"ramone.pb.ActuatorParams.no_load_speed", 0, 1000, kOpen, 0, "rad/s"},
    {"ramone.pb.ActuatorParams.motor_power", 0, 1e5, kOpen, 0, "W"},
    {"ramone.pb.ActuatorParams.c_lim", 0, 1, kOpen, 0, "", kOpen},
    {"ramone.pb.KneeSpringParams.stiffness_small", 0, 1e5, kOpen, 0, "N m/rad"},
    {"ramone.pb.KneeSpringParams.damping_small", 0, 1e4, false, 0, "N m s/rad"},
    {"ramone.pb.KneeSpringParams.small_deflection", -1, 1, false, 0, "rad"},
    {"ramone.pb.KneeSpringParams.sigma", 0, 1, kOpen, 0, "rad"},

    // Robust evaluation: the distributions of a job (control/scenario.h) ...
    {"ramone.pb.RobustnessConfig.scenarios", 1, 256},
    {"ramone.pb.RobustnessConfig.main_body_mass_scale", 0, 10, kOpen},
    {"ramone.pb.RobustnessConfig.ground_stiffness_log_scale", -5, 5},
    {"ramone.pb.RobustnessConfig.ground_damping_log_scale", -5, 5},
    {"ramone.pb.RobustnessConfig.friction", 0, 10},
    {"ramone.pb.RobustnessConfig.time_steps", kStepLo, kStepHi, false, 16, "s"},
    {"ramone.pb.RobustnessConfig.initial_speed_scale", 0, 10, kOpen},
    {"ramone.pb.RobustnessConfig.initial_pitch_offset", -0.5, 0.5, false, 0, "rad"},
    {"ramone.pb.RobustnessConfig.push_time", 0, kMaxEpisode, false, 0, "s"},
    {"ramone.pb.RobustnessConfig.push_duration", 0, 5, kOpen, 0, "s"},
    {"ramone.pb.RobustnessConfig.push_force", 0, 500, false, 0, "N"},
    {"ramone.pb.RobustnessConfig.push_probability", 0, 1},
    {"ramone.pb.RobustnessConfig.encoder_noise", 0, 0.1, false, 0, "rad"},
    {"ramone.pb.RobustnessConfig.rate_noise", 0, 10, false, 0, "rad/s"},
    {"ramone.pb.RobustnessConfig.sensor_delay_probability", 0, 1},
    {"ramone.pb.RobustnessConfig.validation_scenarios", 1, 4096},
    {"ramone.pb.RobustnessConfig.validation_duration_s", 0, kMaxEpisode, kOpen, 0, "s"},
    {"ramone.pb.RobustnessConfig.sensitivity_step", 0, 0.5, kOpen},
    {"ramone.pb.RobustnessConfig.not_walking_penalty", 0, 1e6},
    {"ramone.pb.RobustnessConfig.selection_scenarios", 0, 4096},
    {"ramone.pb.RobustnessConfig.selection_points", 1, 256},
    // ... and one episode's draw from them (control/disturbance.h). A ground scale is e^[-5, 5].
    {"ramone.pb.Scenario.index", 0, 4095},
    {"ramone.pb.Scenario.main_body_mass_scale", 0, 10, kOpen},
    {"ramone.pb.Scenario.ground_stiffness_scale", 0, 150, kOpen},
    {"ramone.pb.Scenario.ground_damping_scale", 0, 150, kOpen},
    {"ramone.pb.Scenario.friction", 0, 10},
    {"ramone.pb.Scenario.time_step", kStepLo, kStepHi, false, 0, "s"},
    {"ramone.pb.Scenario.initial_speed_scale", 0, 10, kOpen},
    {"ramone.pb.Scenario.initial_pitch_offset", -0.5, 0.5, false, 0, "rad"},
    {"ramone.pb.Scenario.push_time", 0, kMaxEpisode, false, 0, "s"},
    {"ramone.pb.Scenario.push_duration", 0, 5, false, 0, "s"},
    {"ramone.pb.Scenario.push_force", -500, 500, false, 0, "N"},
    {"ramone.pb.Scenario.encoder_noise", 0, 0.1, false, 0, "rad"},
    {"ramone.pb.Scenario.rate_noise", 0, 10, false, 0, "rad/s"},
    {"ramone.pb.Scenario.noise_seed", 0, kU64Max},
    {"ramone.pb.Scenario.sensor_delay_steps", 0, 1},

    // A task (coordinator -> worker): its own fields; model, episode and scenario as above.
    {"ramone.pb.Task.task_id", 0, kU64Max},
    {"ramone.pb.Task.x", -1e12, 1e12, false, kMaxDim},
    {"ramone.pb.Task.design_gains", 0, kMaxGain, false, 4},
    {"ramone.pb.Task.speed", kSpeedLo, kSpeedHi, false, 0, "m/s"},
    {"ramone.pb.Task.attempt", 0, kU32Max},
    {"ramone.pb.SimGate.speed", kSpeedLo, kSpeedHi, false, 0, "m/s"},
    {"ramone.pb.SimGate.gains", 0, kMaxGain, false, 4},
    {"ramone.pb.SimGate.seed", 0, kU64Max},
    {"ramone.pb.SimGate.scenarios", 0, 4096},  // as RobotValidationConfig.gate_scenarios
    {"ramone.pb.SimGate.min_walking", 0, 1},
};

constexpr const char* kUniformRange = "ramone.pb.UniformRange";
// Message types a unit of their own checks whole, not row by row: a gait library (a task's
// Task.library, a job's library file) is checked by control::GaitLibrary when it is built
// (every coefficient and initial state finite, speeds and step lengths positive), and its
// numbers are a trajectory optimisation's output, not settings with ranges of their own.
constexpr const char* kCheckedByItsUnit[] = {"ramone.pb.GaitLibrary"};

bool CheckedByItsUnit(const google::protobuf::Descriptor* d) {
  for (const char* name : kCheckedByItsUnit) {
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

void CheckNumber(const google::protobuf::Message& m, const google::protobuf::FieldDescriptor* f,
                 int i, const FieldRange& range, const std::string& name) {
  std::string text;
  const double v = NumberOf(m, f, i, &text);
  if (!InRange(range, v)) {
    throw RangeError(fmt::format("{} = {} is outside {}", name, text, Interval(range)));
  }
}

// CheckRanges with the row `bound` of the enclosing field (a UniformRange's), which bounds the
// numeric fields that have no row of their own.
void Walk(const google::protobuf::Message& m, const std::string& path, const FieldRange* bound) {
  using FD = google::protobuf::FieldDescriptor;
  const auto* reflection = m.GetReflection();
  std::vector<const FD*> fields;
  reflection->ListFields(m, &fields);
  // A number without presence (a proto3 field not marked optional) reads 0 when unset, and 0 is
  // a value: a UniformRange's min, a task's speed. Checked whether listed or not.
  const auto* d = m.GetDescriptor();
  for (int i = 0; i < d->field_count(); ++i) {
    const FD* f = d->field(i);
    if (!f->is_repeated() && !f->has_presence() && IsNumeric(f) &&
        std::find(fields.begin(), fields.end(), f) == fields.end()) {
      fields.push_back(f);
    }
  }
  std::sort(fields.begin(), fields.end(),
            [](const FD* a, const FD* b) { return a->index() < b->index(); });
  for (const FD* f : fields) {
    const std::string name = path + f->name();
    const FieldRange* own = FindFieldRange(f->full_name());
    const FieldRange* range = own != nullptr ? own : bound;
    const int count = f->is_repeated() ? reflection->FieldSize(m, f) : 1;
    if (f->is_repeated()) {
      const int limit = range && range->max_count > 0 ? range->max_count : 1;
      if (count > limit) {
        throw RangeError(fmt::format("{} has {} entries, at most {} allowed", name, count, limit));
      }
    }
    for (int i = 0; i < count; ++i) {
      const std::string at = f->is_repeated() ? fmt::format("{}[{}]", name, i) : name;
      if (f->cpp_type() == FD::CPPTYPE_MESSAGE) {
        if (CheckedByItsUnit(f->message_type())) continue;
        const auto& sub = f->is_repeated() ? reflection->GetRepeatedMessage(m, f, i)
                                           : reflection->GetMessage(m, f);
        const bool uniform = f->message_type()->full_name() == kUniformRange;
        Walk(sub, at + ".", uniform ? own : nullptr);
        if (uniform) {
          const auto& u = static_cast<const pb::UniformRange&>(sub);
          if (u.min() > u.max()) {
            throw RangeError(fmt::format("{}: min {} exceeds max {}", at, u.min(), u.max()));
          }
        }
      } else if (f->cpp_type() == FD::CPPTYPE_ENUM) {
        const int v = f->is_repeated() ? reflection->GetRepeatedEnumValue(m, f, i)
                                       : reflection->GetEnumValue(m, f);
        if (f->enum_type()->FindValueByNumber(v) == nullptr) {
          throw RangeError(
              fmt::format("{} = {} is not a value of {}", at, v, f->enum_type()->name()));
        }
      } else if (IsNumeric(f) && range != nullptr) {
        // A field without a row is a gap field_ranges_test reports (FieldsWithoutRange).
        CheckNumber(m, f, i, *range, at);
      }
    }
  }
}

}  // namespace

std::span<const FieldRange> FieldRanges() { return kFieldRanges; }

const FieldRange* FindFieldRange(const std::string& full_name) {
  for (const FieldRange& r : kFieldRanges) {
    if (full_name == r.field) return &r;
  }
  return nullptr;
}

std::string Interval(const FieldRange& r) {
  return fmt::format("{}{:g}, {:g}{}{}{}", r.lo_open ? "(" : "[", r.lo, r.hi, r.hi_open ? ")" : "]",
                     *r.unit ? " " : "", r.unit);
}

bool InRange(const FieldRange& r, double v) {
  const bool above_lo = r.lo_open ? v > r.lo : v >= r.lo;
  const bool below_hi = r.hi_open ? v < r.hi : v <= r.hi;
  return above_lo && below_hi;  // false for NaN
}

const FieldRange& RangeOf(const std::string& full_name) {
  const FieldRange* r = FindFieldRange(full_name);
  if (r == nullptr) throw std::logic_error("field_ranges: no row for " + full_name);
  return *r;
}

void CheckValue(const std::string& full_name, double v, const std::string& name) {
  const FieldRange& r = RangeOf(full_name);
  if (!InRange(r, v)) throw RangeError(fmt::format("{} = {} is outside {}", name, v, Interval(r)));
}

void CheckRanges(const google::protobuf::Message& m, const std::string& path) {
  Walk(m, path, nullptr);
}

std::vector<std::string> FieldsWithoutRange(const google::protobuf::Descriptor* type) {
  std::vector<std::string> missing;
  std::set<const google::protobuf::Descriptor*> seen;
  std::vector<const google::protobuf::Descriptor*> todo = {type};
  while (!todo.empty()) {
    const auto* d = todo.back();
    todo.pop_back();
    if (!seen.insert(d).second) continue;
    for (int i = 0; i < d->field_count(); ++i) {
      const auto* f = d->field(i);
      if (f->message_type() != nullptr) {
        if (CheckedByItsUnit(f->message_type())) continue;
        // A UniformRange is bounded by the row of the field that holds it.
        if (f->message_type()->full_name() == kUniformRange) {
          if (FindFieldRange(f->full_name()) == nullptr) missing.push_back(f->full_name());
        } else {
          todo.push_back(f->message_type());
        }
      } else if (IsNumeric(f) && FindFieldRange(f->full_name()) == nullptr) {
        missing.push_back(f->full_name());
      }
    }
  }
  return missing;
}

void CheckModel(const pb::ModelParams& m, const std::string& path) {
  CheckRanges(m, path);
  const auto below = [&](bool both, double lo, double hi, const char* a, const char* b) {
    if (both && !(lo < hi)) {
      throw RangeError(fmt::format("{}{} = {} must be < {}{} = {}", path, a, lo, path, b, hi));
    }
  };
  below(m.has_hip_min() && m.has_hip_max(), m.hip_min(), m.hip_max(), "hip_min", "hip_max");
  below(m.has_knee_min() && m.has_knee_max(), m.knee_min(), m.knee_max(), "knee_min", "knee_max");
  below(m.has_foot_radius() && m.has_shank_length(), m.foot_radius(), m.shank_length(),
        "foot_radius", "shank_length");
}

void CheckControlPeriod(double period, double step, const std::string& name,
                        const std::string& step_name) {
  if (period == 0.0) return;  // one model step
  const double n = std::round(period / step);
  if (!(n >= 1) || std::abs(n * step - period) > 1e-12) {
    throw RangeError(
        fmt::format("{} = {} s is not a whole number of {} = {} s", name, period, step_name, step));
  }
}

}  // namespace ramone::wire

namespace ramone::wire {

void CheckTask(const pb::Task& task) {
  CheckRanges(task, "task.");  // an unset speed reads 0, outside its row
  if (task.has_model()) {
    CheckModel(task.model(), "task.model.");
    const bool scenario_step = task.has_scenario() && task.scenario().has_time_step();
    if (scenario_step || task.model().has_time_step()) {
      CheckControlPeriod(task.episode().control_period_s(),
                         scenario_step ? task.scenario().time_step() : task.model().time_step(),
                         "task.episode.control_period_s",
                         scenario_step ? "task.scenario.time_step" : "task.model.time_step");
    }
  }
}

}  // namespace ramone::wire

#include "worker/robot/trial_limits.h"

#include <cmath>
#include <stdexcept>

#include "control/gains.h"
#include "spdlog/fmt/fmt.h"

namespace ramone::robot {
namespace {

bool Finite(double v) { return std::isfinite(v); }

void Require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("robot trial limits: " + what);
}

// "" when lo <= v <= hi (NaN is outside), else the refusal.
std::string Outside(double v, double lo, double hi, const std::string& field, const char* unit,
                    const char* option) {
  if (v >= lo && v <= hi) return "";
  return fmt::format("{} {:g}{} is outside [{:g}, {:g}] ({})", field, v, unit, lo, hi, option);
}

}  // namespace

void Validate(const TrialLimits& l) {
  Require(
      Finite(l.min_speed) && Finite(l.max_speed) && l.min_speed > 0 && l.min_speed <= l.max_speed,
      "--min-speed/--max-speed: the speed range must be finite with 0 < min <= max");
  for (int i = 0; i < control::kGainCount; ++i) {
    const std::string name(control::kGainFields[i].name);
    Require(Finite(l.min_gains[i]) && Finite(l.max_gains[i]) && l.min_gains[i] >= 0 &&
                l.min_gains[i] <= l.max_gains[i],
            "--min-gains/--max-gains: the " + name + " range must be finite with 0 <= min <= max");
  }
  Require(Finite(l.max_duration_s) && l.max_duration_s > 0 && l.max_duration_s <= 600,
          "--max-duration must be in (0, 600] s");
  Require(Finite(l.max_stall_time_s) && l.max_stall_time_s > 0,
          "--max-stall-time must be finite and > 0");
  Require(Finite(l.min_hip_height_m) && l.min_hip_height_m > 0,
          "--min-hip-height must be finite and > 0");
  Require(Finite(l.max_pitch_rad) && l.max_pitch_rad > 0 && l.max_pitch_rad < 3.14159,
          "--max-pitch must be in (0, pi)");
  Require(Finite(l.max_start_push) && l.max_start_push >= 0 && l.max_start_push <= 5,
          "--max-start-push must be in [0, 5] rad per unit deficit");
  Require(Finite(l.max_start_lean) && l.max_start_lean >= 0 && l.max_start_lean <= 2,
          "--max-start-lean must be in [0, 2] rad per unit deficit");
  Require(Finite(l.max_step_recovery) && l.max_step_recovery >= 0 && l.max_step_recovery <= 2,
          "--max-step-recovery must be in [0, 2]");
  Require(Finite(l.max_restart_speed) && l.max_restart_speed >= 0 && l.max_restart_speed <= 1.5,
          "--max-restart-speed must be in [0, 1.5] m/s");
  Require(l.min_steps >= 1, "--min-steps must be >= 1");
  Require(Finite(l.max_speed_tolerance) && l.max_speed_tolerance > 0,
          "--max-speed-tolerance must be finite and > 0");
  Require(l.min_gate_scenarios >= 0 && l.max_gate_scenarios <= 4096 &&
              l.min_gate_scenarios <= l.max_gate_scenarios,
          "--min-gate-scenarios: 0 <= min <= max (" + std::to_string(l.max_gate_scenarios) +
              ") <= 4096");
  Require(l.min_gate_walking >= 0 && l.min_gate_walking <= 1,
          "--gate-min-walking must be in [0, 1]");
}

std::string TrialLimitsRefusal(const TrialLimits& l, const pb::Task& task) {
  std::string why = Outside(task.speed(), l.min_speed, l.max_speed, "task.speed", " m/s",
                            "--min-speed/--max-speed");
  if (!why.empty()) return why;
  if (task.x_size() != control::kGainCount) return "task.x must hold the four gains";
  for (int i = 0; i < control::kGainCount; ++i) {
    why = Outside(task.x(i), l.min_gains[i], l.max_gains[i],
                  "task.x " + std::string(control::kGainFields[i].name), "",
                  "--min-gains/--max-gains");
    if (!why.empty()) return why;
  }
  const pb::EpisodeConfig& e = task.episode();
  if (!e.has_duration_s() || !e.has_stall_time_s() || !e.has_min_hip_height_m() ||
      !e.has_max_pitch_rad() || !e.has_min_steps() || !e.has_speed_tolerance() ||
      !e.has_start_push() || !e.has_start_lean() || !e.has_step_recovery() ||
      !e.has_foot_placement() || !e.has_foot_placement_max_speed() || !e.has_restart_max_speed()) {
    return "task.episode is not resolved (duration, stall, fall and walking rules, the start "
           "push and lean, the step recovery, the foot placement and the restart must be set)";
  }
  why =
      Outside(e.duration_s(), 1e-9, l.max_duration_s, "episode.duration_s", " s", "--max-duration");
  if (!why.empty()) return why;
  why = Outside(e.stall_time_s(), 1e-9, l.max_stall_time_s, "episode.stall_time_s", " s",
                "--max-stall-time");
  if (!why.empty()) return why;
  why = Outside(e.min_hip_height_m(), l.min_hip_height_m, 2.0, "episode.min_hip_height_m", " m",
                "--min-hip-height");
  if (!why.empty()) return why;
  why = Outside(e.max_pitch_rad(), 1e-9, l.max_pitch_rad, "episode.max_pitch_rad", " rad",
                "--max-pitch");
  if (!why.empty()) return why;
  why = Outside(e.start_push(), 0.0, l.max_start_push, "episode.start_push", " rad",
                "--max-start-push");
  if (!why.empty()) return why;
  why = Outside(e.start_lean(), 0.0, l.max_start_lean, "episode.start_lean", " rad",
                "--max-start-lean");
  if (!why.empty()) return why;
  why = Outside(e.step_recovery(), 0.0, l.max_step_recovery, "episode.step_recovery", "",
                "--max-step-recovery");
  if (!why.empty()) return why;
  why = Outside(e.restart_max_speed(), 0.0, l.max_restart_speed, "episode.restart_max_speed",
                " m/s", "--max-restart-speed");
  if (!why.empty()) return why;
  if (e.min_steps() < l.min_steps) {
    return fmt::format("episode.min_steps {} is below {} (--min-steps)", e.min_steps(),
                       l.min_steps);
  }
  return Outside(e.speed_tolerance(), 1e-9, l.max_speed_tolerance, "episode.speed_tolerance", "",
                 "--max-speed-tolerance");
}

}  // namespace ramone::robot

#pragma once

#include <string>

#include "control/gains.h"
#include "proto/task.pb.h"

namespace ramone::robot {

// The limits of a robot trial, set by the robot worker's own configuration (its command line,
// docs/hardware.md), never by the task: a task outside them is refused and logged, never
// clipped. Defaults are safe for RAMone: they admit the project's robot stage (0.1-1.0 m/s, the
// robot-validation job's gain box, 7 s trials from standing with the default fall rules) and
// nothing far from it.
//
// The ranges live in this one struct with the one check below, so that they can later take
// their bounds from the project's range table of numeric fields (coordinator/job_config.cc's
// kFieldRanges) without a second copy: the table would give the outer bounds, this struct the
// robot's tighter ones.
struct TrialLimits {
  double min_speed = 0.1;  // m/s, task.speed within [min_speed, max_speed]
  double max_speed = 1.0;
  // Each gain within [min_gains[i], max_gains[i]], in control::kGainFields' order:
  // k_fc rad, k_fp rad per m/s, k_hip and k_knee N m/rad.
  control::GainArray min_gains = {0.0, 0.0, 0.0, 0.0};
  control::GainArray max_gains = {1.0, 2.0, 2000.0, 2000.0};
  double max_duration_s = 30.0;    // episode.duration_s in (0, max_duration_s]
  double max_stall_time_s = 3.0;   // episode.stall_time_s in (0, max_stall_time_s]
  double min_hip_height_m = 0.20;  // episode.min_hip_height_m >= this (the fall rule's floor)
  double max_pitch_rad = 0.9;      // episode.max_pitch_rad in (0, max_pitch_rad]
  // episode.start_push in [0, max_start_push] rad per unit of relative speed deficit: the trailing
  // knee extends at most max_start_push / 2 rad early (the deficit is clamped at 0.5,
  // control/start_push.h), 1.25 rad by default, the robust jobs' push.
  double max_start_push = 2.5;
  // episode.start_lean in [0, max_start_lean] rad per unit of relative speed deficit: the first
  // step's pitch target leans at most max_start_lean / 2 rad further forward (the deficit is
  // clamped at 0.5, control/start_push.h), 0.5 rad by default.
  double max_start_lean = 1.0;
  // episode.step_recovery in [0, max_step_recovery]: the start push's share at every later
  // touchdown, at most max_step_recovery x 0.5 of the start push's amplitudes, on every step of
  // a trial (from standing too). Off by default: it compares each touchdown's speed with the
  // gait's initial state, which on the built-in library's gaits is not their orbit's touchdown
  // speed, and there it brakes every step (at 0.8-0.9 m/s the hand-tuned gains fall within 2 s
  // with a share of 1, docs/robustness.md, "The step recovery"). A lab enables it knowingly.
  double max_step_recovery = 0.0;
  // episode.restart_max_speed in [0, max_restart_speed] m/s: a trial whose walk rolls back in
  // double support is pushed off again from where its feet are (control/standing_start.h,
  // PlanRestart), with the standing start's motor law. Off by default: the restart begins from
  // a robot that has just stopped against its intended direction, a state no robot trial has
  // been tried in. A lab enables it knowingly.
  double max_restart_speed = 0.0;
  // The walking verdict the gate is judged by: episode.min_steps >= min_steps and
  // episode.speed_tolerance <= max_speed_tolerance (so that a task cannot make any gait "walk").
  int min_steps = 6;
  double max_speed_tolerance = 0.25;
  // The gate's held-out scenarios: at least this many, at least this share walking.
  int min_gate_scenarios = 0;
  double min_gate_walking = 0.875;
  int max_gate_scenarios = 256;  // the re-check's CPU: one episode per scenario
};

// Throws std::invalid_argument naming the field when the limits themselves are bad (a value
// not finite, min > max, a negative gain bound, durations or heights <= 0, a share outside
// [0, 1], scenario counts outside [0, 4096]).
void Validate(const TrialLimits& limits);

// "" when the task's speed, gains and episode (fall, stall and walking rules, duration, start
// push and lean, step recovery) are within `limits`, else what is outside, naming the field and the
// limit, e.g. "task.speed 50 m/s is outside [0.1, 1] (--max-speed)". Needs the four gains
// (control::kGainCount) and a resolved episode (every field set: control::FromTaskProto's rule); a
// missing field is a refusal too.
std::string TrialLimitsRefusal(const TrialLimits& limits, const pb::Task& task);

}  // namespace ramone::robot

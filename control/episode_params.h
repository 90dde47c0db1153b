#pragma once

#include "control/start_push.h"
#include "proto/episode.pb.h"

namespace ramone::control {

// What an episode is, resolved from pb::EpisodeConfig with these defaults.
struct EpisodeParams {
  double duration_s = 7.0;         // t_sim of the paper
  double stall_time_s = 3.0;       // no touchdown for this long ends the episode as a fall
  double min_distance_m = 0.05;    // CoT's distance is clamped below at this (m)
  double speed_tolerance = 0.25;   // walking: |mean speed - desired| <= this * desired
  int min_steps = 6;               // walking: at least this many alternating steps
  double min_hip_height_m = 0.25;  // fall: hip axis below this height (m)
  double max_pitch_rad = 0.9;      // fall: |main body pitch| above this (rad)
  // How the episode begins: pb::START_ORBIT, on the gait's orbit (simulation only), or
  // pb::START_STANDING, standing still (control/standing_start.h); never START_UNSPECIFIED.
  pb::EpisodeStart start = pb::START_ORBIT;
  double control_period_s = 0.0;  // controller period (s); 0: one model time step
  StartPush start_push;           // the controller's (control/start_push.h); off by default
  // The speed the foot placement corrects (control/hzd_controller.h), FOOT_PLACEMENT_THIS_STEP
  // at desired speeds up to foot_placement_max_speed (m/s; 1.5: every speed a task may have)
  pb::FootPlacementSpeed foot_placement = pb::FOOT_PLACEMENT_LAST_STEP;
  double foot_placement_max_speed = 1.5;
  // The restart from double support at desired speeds up to this (m/s; control/standing_start.h,
  // PlanRestart); 0: never
  double restart_max_speed = 0.0;
};

// Fills the defaults of unset fields. Throws std::invalid_argument (wire::RangeError) naming the
// field ("episode.duration_s = -1 is outside (0, 600] s") when a set value is outside its row of
// the one range table (proto/field_ranges.h). Whether the control period is a whole number of
// the model's time steps is the cross-field rule wire::CheckControlPeriod, checked where the
// model is known.
EpisodeParams ResolveEpisodeParams(const pb::EpisodeConfig& config);

// The episode a Task carries (coordinator -> worker): every field set, `start`,
// `control_period_s` (0: one model time step), the foot placement and its maximum speed, the
// restart's maximum speed and the start push's phase and maximum speed too, so the worker reads
// it with FromTaskProto and fills in nothing.
pb::EpisodeConfig ToTaskProto(const EpisodeParams& params);

// The params of a Task's episode. Throws std::invalid_argument naming the first unset field
// ("task.episode.duration_s is not set: ...", an episode the coordinator did not resolve) or a
// value out of the ranges ResolveEpisodeParams accepts (control_period_s may be 0).
EpisodeParams FromTaskProto(const pb::EpisodeConfig& episode);

// The params as a config that resolves to them: every field set, except `start` at START_ORBIT,
// `control_period_s` at 0 (one model step), the push with start_push.gain, lean and recovery 0
// and the foot placement at FOOT_PLACEMENT_LAST_STEP and restart_max_speed at 0, which are left
// unset because unset means them.
// ToProto(EpisodeParams{}) is the coordinator's default episode section.
pb::EpisodeConfig ToProto(const EpisodeParams& params);

}  // namespace ramone::control

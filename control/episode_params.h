#pragma once

#include <cstdint>

#include "proto/ramone.pb.h"

namespace ramone::control {

// How an episode begins: on the gait's orbit (simulation only) or standing still
// (control/standing_start.h).
enum class EpisodeStart : std::uint8_t { kOrbit, kStanding };

// What an episode is, resolved from pb::EpisodeConfig with these defaults.
struct EpisodeParams {
  double duration_s = 7.0;         // t_sim of the paper
  double stall_time_s = 3.0;       // no touchdown for this long ends the episode as a fall
  double min_distance_m = 0.05;    // CoT's distance is clamped below at this (m)
  double speed_tolerance = 0.25;   // walking: |mean speed - desired| <= this * desired
  int min_steps = 6;               // walking: at least this many alternating steps
  double min_hip_height_m = 0.25;  // fall: hip axis below this height (m)
  double max_pitch_rad = 0.9;      // fall: |main body pitch| above this (rad)
  EpisodeStart start = EpisodeStart::kOrbit;
  double control_period_s = 0.0;  // controller period (s); 0: one model time step
};

// Fills the defaults of unset fields. Throws std::invalid_argument naming the field when a set
// value is out of range (non-finite, duration <= 0, stall <= 0, distance <= 0, tolerance <= 0,
// min_steps < 1, height <= 0, pitch <= 0, control period <= 0).
EpisodeParams ResolveEpisodeParams(const pb::EpisodeConfig& config);

// The params as a config that resolves to them: every field set, except `start` at kOrbit and
// `control_period_s` at 0 (one model step), which are left unset because unset means them.
// ToProto(EpisodeParams{}) is the coordinator's default episode section.
pb::EpisodeConfig ToProto(const EpisodeParams& params);

}  // namespace ramone::control

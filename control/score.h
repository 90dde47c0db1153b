#pragma once

#include "control/episode_log.h"
#include "control/episode_params.h"
#include "proto/episode.pb.h"

namespace ramone::control {

// The paper's cost constants ("Evaluating Performance").
inline constexpr double kFallBase = 100.0;      // cost of any fall
inline constexpr double kFallPerSecond = 20.0;  // per second of t_sim left after the fall
inline constexpr double kCotWeight = 30.0;
inline constexpr double kSpeedWeight = 1000.0;  // per (m/s)^2 of speed error

// Scores a finished log (wall_time left 0, the caller fills it):
//   distance  d = x_end - x_start;  CoT = E / (m g max(d, min_distance))
//   mean speed = (x_end - x_w) / (t_end - t_w) over the log's window (0 for an empty window)
//   cost = 100 + 20 (t_sim - t_fall)               on a fall (a stall included)
//   cost = 30 CoT + 1000 (desired - mean speed)^2  otherwise
//   walking = no fall, steps >= min_steps, alternating, |mean - desired| <= tolerance * desired
// mass_kg is the robot's total mass, gravity in m/s^2.
pb::EpisodeResult Score(const EpisodeLog& log, const EpisodeParams& params, double desired_speed,
                        double mass_kg, double gravity);

}  // namespace ramone::control

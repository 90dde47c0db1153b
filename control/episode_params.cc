#include "control/episode_params.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace ramone::control {
namespace {

double Positive(bool has, double value, double fallback, const char* field) {
  if (!has) return fallback;
  if (!std::isfinite(value) || value <= 0.0) {
    throw std::invalid_argument(std::string("EpisodeConfig.") + field +
                                " must be finite and > 0, got " + std::to_string(value));
  }
  return value;
}

}  // namespace

EpisodeParams ResolveEpisodeParams(const pb::EpisodeConfig& c) {
  EpisodeParams p;
  p.duration_s = Positive(c.has_duration_s(), c.duration_s(), p.duration_s, "duration_s");
  p.stall_time_s = Positive(c.has_stall_time_s(), c.stall_time_s(), p.stall_time_s, "stall_time_s");
  p.min_distance_m =
      Positive(c.has_min_distance_m(), c.min_distance_m(), p.min_distance_m, "min_distance_m");
  p.speed_tolerance =
      Positive(c.has_speed_tolerance(), c.speed_tolerance(), p.speed_tolerance, "speed_tolerance");
  p.min_hip_height_m = Positive(c.has_min_hip_height_m(), c.min_hip_height_m(), p.min_hip_height_m,
                                "min_hip_height_m");
  p.max_pitch_rad =
      Positive(c.has_max_pitch_rad(), c.max_pitch_rad(), p.max_pitch_rad, "max_pitch_rad");
  p.control_period_s = Positive(c.has_control_period_s(), c.control_period_s(), p.control_period_s,
                                "control_period_s");
  if (c.has_start()) {
    p.start = c.start() == pb::START_STANDING ? EpisodeStart::kStanding : EpisodeStart::kOrbit;
  }
  if (c.has_min_steps()) {
    if (c.min_steps() < 1) {
      throw std::invalid_argument("EpisodeConfig.min_steps must be >= 1, got " +
                                  std::to_string(c.min_steps()));
    }
    p.min_steps = c.min_steps();
  }
  return p;
}

pb::EpisodeConfig ToProto(const EpisodeParams& p) {
  pb::EpisodeConfig c;
  c.set_duration_s(p.duration_s);
  c.set_stall_time_s(p.stall_time_s);
  c.set_min_distance_m(p.min_distance_m);
  c.set_speed_tolerance(p.speed_tolerance);
  c.set_min_steps(p.min_steps);
  c.set_min_hip_height_m(p.min_hip_height_m);
  c.set_max_pitch_rad(p.max_pitch_rad);
  if (p.start == EpisodeStart::kStanding) c.set_start(pb::START_STANDING);
  if (p.control_period_s > 0.0) c.set_control_period_s(p.control_period_s);
  return c;
}

}  // namespace ramone::control

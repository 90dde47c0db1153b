#include "control/episode_params.h"

#include <google/protobuf/descriptor.h>

#include <cmath>
#include <stdexcept>
#include <string>

namespace ramone::control {
namespace {

void Positive(double value, const char* field) {
  if (!std::isfinite(value) || value <= 0.0) {
    throw std::invalid_argument(std::string("EpisodeConfig.") + field +
                                " must be finite and > 0, got " + std::to_string(value));
  }
}

// The config's set fields over `p`.
EpisodeParams Overlay(EpisodeParams p, const pb::EpisodeConfig& c) {
  if (c.has_duration_s()) p.duration_s = c.duration_s();
  if (c.has_stall_time_s()) p.stall_time_s = c.stall_time_s();
  if (c.has_min_distance_m()) p.min_distance_m = c.min_distance_m();
  if (c.has_speed_tolerance()) p.speed_tolerance = c.speed_tolerance();
  if (c.has_min_hip_height_m()) p.min_hip_height_m = c.min_hip_height_m();
  if (c.has_max_pitch_rad()) p.max_pitch_rad = c.max_pitch_rad();
  if (c.has_control_period_s()) p.control_period_s = c.control_period_s();
  if (c.has_start_push()) p.start_push = c.start_push();
  if (c.has_start_push_phase()) p.start_push_phase = c.start_push_phase();
  if (c.has_start_push_max_speed()) p.start_push_max_speed = c.start_push_max_speed();
  if (c.has_start()) {
    p.start = c.start() == pb::START_STANDING ? EpisodeStart::kStanding : EpisodeStart::kOrbit;
  }
  if (c.has_min_steps()) p.min_steps = c.min_steps();
  return p;
}

// Throws std::invalid_argument naming the first field out of range (control_period_s: 0 is one
// model time step).
void Check(const EpisodeParams& p) {
  Positive(p.duration_s, "duration_s");
  Positive(p.stall_time_s, "stall_time_s");
  Positive(p.min_distance_m, "min_distance_m");
  Positive(p.speed_tolerance, "speed_tolerance");
  Positive(p.min_hip_height_m, "min_hip_height_m");
  Positive(p.max_pitch_rad, "max_pitch_rad");
  if (p.control_period_s != 0.0) Positive(p.control_period_s, "control_period_s");
  if (!std::isfinite(p.start_push) || p.start_push < 0.0 || p.start_push > 5.0) {
    throw std::invalid_argument("EpisodeConfig.start_push must be within [0, 5] rad, got " +
                                std::to_string(p.start_push));
  }
  if (!std::isfinite(p.start_push_phase) || p.start_push_phase <= 0.0 || p.start_push_phase > 1.0) {
    throw std::invalid_argument("EpisodeConfig.start_push_phase must be within (0, 1], got " +
                                std::to_string(p.start_push_phase));
  }
  if (!std::isfinite(p.start_push_max_speed) || p.start_push_max_speed < 0.0 ||
      p.start_push_max_speed > 2.0) {
    throw std::invalid_argument(
        "EpisodeConfig.start_push_max_speed must be within [0, 2] m/s, got " +
        std::to_string(p.start_push_max_speed));
  }
  if (p.min_steps < 1) {
    throw std::invalid_argument("EpisodeConfig.min_steps must be >= 1, got " +
                                std::to_string(p.min_steps));
  }
}

}  // namespace

EpisodeParams ResolveEpisodeParams(const pb::EpisodeConfig& c) {
  // A config that sets the control period sets a period; unset is one model time step.
  if (c.has_control_period_s()) Positive(c.control_period_s(), "control_period_s");
  const EpisodeParams p = Overlay(EpisodeParams{}, c);
  Check(p);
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
  if (p.start_push > 0.0) {
    c.set_start_push(p.start_push);
    c.set_start_push_phase(p.start_push_phase);
    c.set_start_push_max_speed(p.start_push_max_speed);
  }
  return c;
}

pb::EpisodeConfig ToTaskProto(const EpisodeParams& p) {
  pb::EpisodeConfig c = ToProto(p);
  c.set_start(p.start == EpisodeStart::kStanding ? pb::START_STANDING : pb::START_ORBIT);
  c.set_control_period_s(p.control_period_s);
  c.set_start_push(p.start_push);
  c.set_start_push_phase(p.start_push_phase);
  c.set_start_push_max_speed(p.start_push_max_speed);
  return c;
}

EpisodeParams FromTaskProto(const pb::EpisodeConfig& c) {
  const google::protobuf::Reflection* reflection = c.GetReflection();
  const google::protobuf::Descriptor* descriptor = c.GetDescriptor();
  for (int i = 0; i < descriptor->field_count(); ++i) {
    const google::protobuf::FieldDescriptor* f = descriptor->field(i);
    if (!reflection->HasField(c, f)) {
      throw std::invalid_argument("task.episode." + f->name() +
                                  " is not set: the coordinator sends the resolved episode");
    }
  }
  const EpisodeParams p = Overlay(EpisodeParams{}, c);
  Check(p);
  return p;
}

}  // namespace ramone::control

#include "control/episode_params.h"

#include <google/protobuf/descriptor.h>

#include <stdexcept>
#include <string>

#include "proto/field_ranges.h"

namespace ramone::control {
namespace {

// The config's set fields over `p`.
EpisodeParams Overlay(EpisodeParams p, const pb::EpisodeConfig& c) {
  if (c.has_duration_s()) p.duration_s = c.duration_s();
  if (c.has_stall_time_s()) p.stall_time_s = c.stall_time_s();
  if (c.has_min_distance_m()) p.min_distance_m = c.min_distance_m();
  if (c.has_speed_tolerance()) p.speed_tolerance = c.speed_tolerance();
  if (c.has_min_hip_height_m()) p.min_hip_height_m = c.min_hip_height_m();
  if (c.has_max_pitch_rad()) p.max_pitch_rad = c.max_pitch_rad();
  if (c.has_control_period_s()) p.control_period_s = c.control_period_s();
  if (c.has_start_push()) p.start_push.gain = c.start_push();
  if (c.has_start_push_phase()) p.start_push.phase = c.start_push_phase();
  if (c.has_start_push_max_speed()) p.start_push.max_speed = c.start_push_max_speed();
  if (c.has_start_lean()) p.start_push.lean = c.start_lean();
  if (c.has_step_recovery()) p.start_push.recovery = c.step_recovery();
  // Resolved, the start is one of the two: unspecified is the orbit.
  if (c.has_start()) {
    p.start = c.start() == pb::START_STANDING ? pb::START_STANDING : pb::START_ORBIT;
  }
  if (c.has_min_steps()) p.min_steps = c.min_steps();
  if (c.has_foot_placement()) p.foot_placement = c.foot_placement();
  if (c.has_foot_placement_max_speed()) p.foot_placement_max_speed = c.foot_placement_max_speed();
  if (c.has_restart_max_speed()) p.restart_max_speed = c.restart_max_speed();
  return p;
}

// The start push's five fields.
void SetStartPush(const StartPush& push, pb::EpisodeConfig* c) {
  c->set_start_push(push.gain);
  c->set_start_push_phase(push.phase);
  c->set_start_push_max_speed(push.max_speed);
  c->set_start_lean(push.lean);
  c->set_step_recovery(push.recovery);
}

}  // namespace

EpisodeParams ResolveEpisodeParams(const pb::EpisodeConfig& c) {
  wire::CheckRanges(c, "episode.");
  return Overlay(EpisodeParams{}, c);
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
  if (p.start == pb::START_STANDING) c.set_start(pb::START_STANDING);
  if (p.control_period_s > 0.0) c.set_control_period_s(p.control_period_s);
  if (p.start_push.gain > 0.0 || p.start_push.lean > 0.0 || p.start_push.recovery > 0.0) {
    SetStartPush(p.start_push, &c);
  }
  if (p.foot_placement != pb::FOOT_PLACEMENT_LAST_STEP) {
    c.set_foot_placement(p.foot_placement);
    c.set_foot_placement_max_speed(p.foot_placement_max_speed);
  }
  if (p.restart_max_speed > 0.0) c.set_restart_max_speed(p.restart_max_speed);
  return c;
}

pb::EpisodeConfig ToTaskProto(const EpisodeParams& p) {
  pb::EpisodeConfig c = ToProto(p);
  c.set_start(p.start);
  c.set_control_period_s(p.control_period_s);
  c.set_foot_placement(p.foot_placement);
  c.set_foot_placement_max_speed(p.foot_placement_max_speed);
  c.set_restart_max_speed(p.restart_max_speed);
  SetStartPush(p.start_push, &c);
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
  wire::CheckRanges(c, "task.episode.");
  return Overlay(EpisodeParams{}, c);
}

}  // namespace ramone::control

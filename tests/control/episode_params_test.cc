#include "control/episode_params.h"

#include <google/protobuf/descriptor.h>
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace ramone::control {
namespace {

TEST(EpisodeParams, DefaultsAndBadFields) {
  const EpisodeParams p = ResolveEpisodeParams(pb::EpisodeConfig{});
  EXPECT_EQ(p.duration_s, 7.0);
  EXPECT_EQ(p.stall_time_s, 3.0);
  EXPECT_EQ(p.min_steps, 6);
  EXPECT_EQ(p.speed_tolerance, 0.25);
  pb::EpisodeConfig c;
  c.set_duration_s(-1.0);
  try {
    ResolveEpisodeParams(c);
    FAIL() << "negative duration accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("duration_s"), std::string::npos);
  }
  pb::EpisodeConfig m;
  m.set_min_distance_m(std::nan(""));
  EXPECT_THROW(ResolveEpisodeParams(m), std::invalid_argument);
  pb::EpisodeConfig s;
  s.set_min_steps(0);
  EXPECT_THROW(ResolveEpisodeParams(s), std::invalid_argument);
  EXPECT_EQ(p.start_push.gain, 0.0);  // the start push is off by default
}

TEST(EpisodeParams, StartPushFieldsAndTheirRanges) {
  pb::EpisodeConfig push;
  push.set_start_push(2.5);
  push.set_start_push_phase(0.4);
  push.set_start_push_max_speed(0.75);
  push.set_start_lean(1.2);
  push.set_step_recovery(0.7);
  const EpisodeParams q = ResolveEpisodeParams(push);
  EXPECT_EQ(q.start_push.recovery, 0.7);
  EXPECT_EQ(q.start_push.gain, 2.5);
  EXPECT_EQ(q.start_push.phase, 0.4);
  EXPECT_EQ(q.start_push.max_speed, 0.75);
  EXPECT_EQ(q.start_push.lean, 1.2);
  EXPECT_EQ(ResolveEpisodeParams(pb::EpisodeConfig{}).start_push.lean, 0.0);  // off by default
  // A task carries the lean, 0 included; a config shows it when it is on.
  EXPECT_EQ(FromTaskProto(ToTaskProto(q)).start_push.lean, 1.2);
  EXPECT_TRUE(ToTaskProto(EpisodeParams{}).has_start_lean());
  EXPECT_FALSE(ToProto(EpisodeParams{}).has_start_lean());
  EXPECT_EQ(FromTaskProto(ToTaskProto(q)).start_push.recovery, 0.7);
  EXPECT_TRUE(ToTaskProto(EpisodeParams{}).has_step_recovery());
  EXPECT_FALSE(ToProto(EpisodeParams{}).has_step_recovery());
  EXPECT_EQ(ResolveEpisodeParams(pb::EpisodeConfig{}).start_push.recovery, 0.0);
  EpisodeParams lean_only;
  lean_only.start_push.lean = 0.9;
  EXPECT_EQ(ResolveEpisodeParams(ToProto(lean_only)).start_push.lean, 0.9);
  for (const auto& [field, value] : {std::pair<const char*, double>{"start_push", -1.0},
                                     {"start_push", 6.0},
                                     {"start_push_phase", 0.0},
                                     {"start_push_phase", 1.5},
                                     {"start_push_max_speed", -0.1},
                                     {"start_push_max_speed", std::nan("")},
                                     {"start_lean", -0.1},
                                     {"start_lean", 2.5},
                                     {"step_recovery", -0.1},
                                     {"step_recovery", 2.5}}) {
    pb::EpisodeConfig bad;
    const std::string name = field;
    if (name == "start_push") bad.set_start_push(value);
    if (name == "start_push_phase") bad.set_start_push_phase(value);
    if (name == "start_push_max_speed") bad.set_start_push_max_speed(value);
    if (name == "start_lean") bad.set_start_lean(value);
    if (name == "step_recovery") bad.set_step_recovery(value);
    try {
      ResolveEpisodeParams(bad);
      FAIL() << name << " = " << value << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    }
  }
}

TEST(EpisodeParams, ToProtoResolvesToTheSameParams) {
  const pb::EpisodeConfig d = ToProto(EpisodeParams{});
  EXPECT_TRUE(d.has_min_hip_height_m());
  EXPECT_TRUE(d.has_max_pitch_rad());
  EXPECT_EQ(d.min_hip_height_m(), 0.25);
  EXPECT_EQ(d.max_pitch_rad(), 0.9);
  EXPECT_FALSE(d.has_start());
  EXPECT_FALSE(d.has_control_period_s());
  EXPECT_FALSE(d.has_start_push());
  EpisodeParams p;
  p.duration_s = 2.5;
  p.min_steps = 3;
  p.max_pitch_rad = 0.7;
  p.start = pb::START_STANDING;
  p.control_period_s = 0.001;
  p.start_push = {.gain = 2.5, .phase = 0.4, .max_speed = 0.75};
  const EpisodeParams r = ResolveEpisodeParams(ToProto(p));
  EXPECT_EQ(r.duration_s, 2.5);
  EXPECT_EQ(r.stall_time_s, p.stall_time_s);
  EXPECT_EQ(r.min_distance_m, p.min_distance_m);
  EXPECT_EQ(r.speed_tolerance, p.speed_tolerance);
  EXPECT_EQ(r.min_steps, 3);
  EXPECT_EQ(r.min_hip_height_m, p.min_hip_height_m);
  EXPECT_EQ(r.max_pitch_rad, 0.7);
  EXPECT_EQ(r.start, pb::START_STANDING);
  EXPECT_EQ(r.control_period_s, 0.001);
  EXPECT_EQ(r.start_push.gain, 2.5);
  EXPECT_EQ(r.start_push.phase, 0.4);
  EXPECT_EQ(r.start_push.max_speed, 0.75);
  EXPECT_EQ(r.foot_placement, pb::FOOT_PLACEMENT_LAST_STEP);
}

// The foot placement's speed: unset is the last step's, and written only when it is not; a
// value that is not one of FootPlacementSpeed's is refused by name.
TEST(EpisodeParams, TheFootPlacementsSpeedAndTheRestart) {
  EXPECT_FALSE(ToProto(EpisodeParams{}).has_foot_placement());
  EXPECT_EQ(ResolveEpisodeParams({}).foot_placement, pb::FOOT_PLACEMENT_LAST_STEP);
  EXPECT_EQ(ResolveEpisodeParams({}).foot_placement_max_speed, 1.5);
  EpisodeParams p;
  p.foot_placement = pb::FOOT_PLACEMENT_THIS_STEP;
  p.foot_placement_max_speed = 0.25;
  EXPECT_EQ(ToProto(p).foot_placement(), pb::FOOT_PLACEMENT_THIS_STEP);
  EXPECT_EQ(ResolveEpisodeParams(ToProto(p)).foot_placement, pb::FOOT_PLACEMENT_THIS_STEP);
  EXPECT_EQ(ResolveEpisodeParams(ToProto(p)).foot_placement_max_speed, 0.25);
  EXPECT_EQ(FromTaskProto(ToTaskProto(p)).foot_placement, pb::FOOT_PLACEMENT_THIS_STEP);
  EXPECT_EQ(FromTaskProto(ToTaskProto(p)).foot_placement_max_speed, 0.25);
  // The restart's maximum speed likewise: unset is 0, never.
  EXPECT_FALSE(ToProto(EpisodeParams{}).has_restart_max_speed());
  EXPECT_EQ(ResolveEpisodeParams({}).restart_max_speed, 0.0);
  p.restart_max_speed = 0.25;
  EXPECT_EQ(ResolveEpisodeParams(ToProto(p)).restart_max_speed, 0.25);
  EXPECT_EQ(FromTaskProto(ToTaskProto(p)).restart_max_speed, 0.25);
  EXPECT_EQ(FromTaskProto(ToTaskProto(EpisodeParams{})).foot_placement,
            pb::FOOT_PLACEMENT_LAST_STEP);
  pb::EpisodeConfig bad;
  bad.set_foot_placement(static_cast<pb::FootPlacementSpeed>(7));
  try {
    ResolveEpisodeParams(bad);
    FAIL() << "foot_placement 7 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("episode.foot_placement = 7"), std::string::npos)
        << e.what();
  }
  pb::EpisodeConfig task = ToTaskProto(EpisodeParams{});
  task.set_foot_placement(static_cast<pb::FootPlacementSpeed>(7));
  EXPECT_THROW(FromTaskProto(task), std::invalid_argument);
}

TEST(EpisodeParams, ATasksEpisodeHasEveryFieldAndReadsBackWithoutDefaults) {
  EpisodeParams p;
  p.duration_s = 2.5;
  p.start = pb::START_STANDING;
  p.start_push.phase = 0.4;  // kept even with the push off: the worker fills in nothing
  const pb::EpisodeConfig t = ToTaskProto(p);
  const google::protobuf::Descriptor* d = t.GetDescriptor();
  for (int i = 0; i < d->field_count(); ++i)
    EXPECT_TRUE(t.GetReflection()->HasField(t, d->field(i))) << d->field(i)->name();
  EXPECT_EQ(t.control_period_s(), 0.0);  // one model time step
  const EpisodeParams r = FromTaskProto(t);
  EXPECT_EQ(r.duration_s, 2.5);
  EXPECT_EQ(r.start, pb::START_STANDING);
  EXPECT_EQ(r.control_period_s, 0.0);
  EXPECT_EQ(r.start_push.gain, 0.0);
  EXPECT_EQ(r.start_push.phase, 0.4);
  EXPECT_EQ(r.min_steps, p.min_steps);
  // The same params as the config they came from resolves to.
  pb::EpisodeConfig config;
  config.set_duration_s(2.5);
  config.set_start(pb::START_STANDING);
  const EpisodeParams c = ResolveEpisodeParams(config);
  EXPECT_EQ(FromTaskProto(ToTaskProto(c)).duration_s, c.duration_s);
  EXPECT_EQ(FromTaskProto(ToTaskProto(c)).stall_time_s, c.stall_time_s);
  // Unset fields are refused by name, never filled in; bad values as from a config.
  for (const char* field : {"duration_s", "start", "control_period_s", "start_push_max_speed"}) {
    pb::EpisodeConfig missing = t;
    missing.GetReflection()->ClearField(&missing, d->FindFieldByName(field));
    try {
      FromTaskProto(missing);
      FAIL() << field << " unset accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("task.episode.") + field), std::string::npos)
          << e.what();
    }
  }
  pb::EpisodeConfig bad = t;
  bad.set_min_steps(0);
  EXPECT_THROW(FromTaskProto(bad), std::invalid_argument);
  bad = t;
  bad.set_control_period_s(-0.001);
  EXPECT_THROW(FromTaskProto(bad), std::invalid_argument);
  // A config's control period 0 is one model time step, as a task's.
  pb::EpisodeConfig zero;
  zero.set_control_period_s(0.0);
  EXPECT_EQ(ResolveEpisodeParams(zero).control_period_s, 0.0);
  zero.set_control_period_s(0.2);
  EXPECT_THROW(ResolveEpisodeParams(zero), std::invalid_argument);
}

}  // namespace
}  // namespace ramone::control

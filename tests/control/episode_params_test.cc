#include "control/episode_params.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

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
}

TEST(EpisodeParams, ToProtoResolvesToTheSameParams) {
  const pb::EpisodeConfig d = ToProto(EpisodeParams{});
  EXPECT_TRUE(d.has_min_hip_height_m());
  EXPECT_TRUE(d.has_max_pitch_rad());
  EXPECT_EQ(d.min_hip_height_m(), 0.25);
  EXPECT_EQ(d.max_pitch_rad(), 0.9);
  EXPECT_FALSE(d.has_start());
  EXPECT_FALSE(d.has_control_period_s());
  EpisodeParams p;
  p.duration_s = 2.5;
  p.min_steps = 3;
  p.max_pitch_rad = 0.7;
  p.start = EpisodeStart::kStanding;
  p.control_period_s = 0.001;
  const EpisodeParams r = ResolveEpisodeParams(ToProto(p));
  EXPECT_EQ(r.duration_s, 2.5);
  EXPECT_EQ(r.stall_time_s, p.stall_time_s);
  EXPECT_EQ(r.min_distance_m, p.min_distance_m);
  EXPECT_EQ(r.speed_tolerance, p.speed_tolerance);
  EXPECT_EQ(r.min_steps, 3);
  EXPECT_EQ(r.min_hip_height_m, p.min_hip_height_m);
  EXPECT_EQ(r.max_pitch_rad, 0.7);
  EXPECT_EQ(r.start, EpisodeStart::kStanding);
  EXPECT_EQ(r.control_period_s, 0.001);
}

}  // namespace
}  // namespace ramone::control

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

}  // namespace
}  // namespace ramone::control

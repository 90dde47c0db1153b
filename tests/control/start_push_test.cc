#include "control/start_push.h"

#include <gtest/gtest.h>

namespace ramone::control {
namespace {

TEST(StartPushTest, AmplitudeIsTheGainTimesTheClampedSpeedDeficit) {
  const StartPush push{.gain = 2.5, .phase = 0.5, .max_speed = 0.75};
  // d = 1 - 0.3 / 0.4 = 0.25.
  EXPECT_DOUBLE_EQ(push.Amplitude(0.4, 0.3, 0.4), 2.5 * 0.25);
  // d is clamped to [0, 0.5]: a start at rest pushes by half the gain, a fast one not at all.
  EXPECT_EQ(push.Amplitude(0.4, 0.0, 0.4), 1.25);
  EXPECT_EQ(push.Amplitude(0.4, 0.5, 0.4), 0.0);
  EXPECT_EQ(push.Amplitude(0.4, 0.4, 0.4), 0.0);  // the orbit's own start
}

TEST(StartPushTest, OffByDefaultAboveItsMaximumSpeedAndWithoutAnOrbitSpeed) {
  EXPECT_EQ(StartPush{}.Amplitude(0.4, 0.0, 0.4), 0.0);
  const StartPush push{.gain = 2.5, .phase = 0.5, .max_speed = 0.75};
  EXPECT_EQ(push.Amplitude(0.75, 0.0, 0.4), 1.25);  // up to max_speed inclusive
  EXPECT_EQ(push.Amplitude(0.8, 0.0, 0.4), 0.0);
  EXPECT_EQ(push.Amplitude(0.4, 0.0, 0.0), 0.0);
}

}  // namespace
}  // namespace ramone::control

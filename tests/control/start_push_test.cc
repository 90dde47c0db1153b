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

TEST(StartPushTest, AGaitsOwnPushReplacesTheEpisodesAtAnySpeed) {
  const StartPush episode{.gain = 2.5, .phase = 0.5, .max_speed = 0.75};
  // 0: the episode's, as it is.
  const StartPush same = WithGaitStartPush(episode, {});
  EXPECT_EQ(same.gain, 2.5);
  EXPECT_EQ(same.phase, 0.5);
  EXPECT_EQ(same.max_speed, 0.75);
  // The gait's gain applies above the episode's maximum speed too, and with the episode's off.
  const StartPush own = WithGaitStartPush(StartPush{}, {.gain = 4.0, .phase = 0.8});
  EXPECT_EQ(own.gain, 4.0);
  EXPECT_EQ(own.phase, 0.8);
  EXPECT_EQ(own.Amplitude(1.0, 0.0, 0.4), 2.0);
  // A phase alone keeps the episode's gain and its maximum speed.
  const StartPush phase = WithGaitStartPush(episode, {.phase = 0.8});
  EXPECT_EQ(phase.gain, 2.5);
  EXPECT_EQ(phase.phase, 0.8);
  EXPECT_EQ(phase.Amplitude(0.8, 0.0, 0.4), 0.0);
}

TEST(StartPushTest, TheLeanIsItsGainTimesTheSameDeficitAndOnWithoutTheKneePush) {
  const StartPush push{.gain = 0.0, .phase = 0.5, .max_speed = 0.75, .lean = 1.2};
  EXPECT_DOUBLE_EQ(push.Deficit(0.4, 0.3, 0.4), 0.25);
  EXPECT_DOUBLE_EQ(push.LeanAmplitude(0.4, 0.3, 0.4), 1.2 * 0.25);
  EXPECT_EQ(push.Amplitude(0.4, 0.3, 0.4), 0.0);      // the knee push stays off
  EXPECT_EQ(push.LeanAmplitude(0.4, 0.0, 0.4), 0.6);  // clamped at half the lean
  EXPECT_EQ(push.LeanAmplitude(0.4, 0.5, 0.4), 0.0);  // faster than the orbit
  EXPECT_EQ(push.LeanAmplitude(0.8, 0.0, 0.4), 0.0);  // above max_speed
  EXPECT_EQ(StartPush{}.LeanAmplitude(0.4, 0.0, 0.4), 0.0);
}

TEST(StartPushTest, AGaitsOwnLeanReplacesTheEpisodesAtAnySpeed) {
  const StartPush episode{.gain = 2.5, .phase = 0.5, .max_speed = 0.75, .lean = 1.0};
  EXPECT_EQ(WithGaitStartPush(episode, {}).lean, 1.0);
  const StartPush own = WithGaitStartPush(episode, {.lean = 0.4});
  EXPECT_EQ(own.lean, 0.4);
  EXPECT_EQ(own.gain, 2.5);
  EXPECT_DOUBLE_EQ(own.LeanAmplitude(1.0, 0.0, 0.4), 0.2);  // above the episode's 0.75 m/s
}

TEST(StartPushTest, TheStepRecoveryScalesBothPartsByTheSignedClampedSpeedError) {
  const StartPush push{.gain = 2.5, .phase = 0.5, .max_speed = 0.75, .lean = 1.0, .recovery = 0.8};
  // A slow touchdown: e = 1 - 0.3 / 0.4 = 0.25, both parts forward.
  StartPush::Amplitudes a = push.Recovery(0.4, 0.3, 0.4);
  EXPECT_DOUBLE_EQ(a.knee, 0.8 * 2.5 * 0.25);
  EXPECT_DOUBLE_EQ(a.lean, 0.8 * 1.0 * 0.25);
  // A fast one brakes: e = 1 - 0.44 / 0.4 = -0.1, both parts negative.
  a = push.Recovery(0.4, 0.44, 0.4);
  EXPECT_NEAR(a.knee, 0.8 * 2.5 * -0.1, 1e-12);
  EXPECT_NEAR(a.lean, 0.8 * 1.0 * -0.1, 1e-12);
  // Clamped: a stop at 0.5, a surplus at kMaxRecoverySurplus.
  EXPECT_DOUBLE_EQ(push.Recovery(0.4, 0.0, 0.4).knee, 0.8 * 2.5 * 0.5);
  EXPECT_DOUBLE_EQ(push.Recovery(0.4, 0.8, 0.4).lean, -0.8 * StartPush::kMaxRecoverySurplus);
  // Off: by default, above max_speed, without an orbit speed, and with recovery 0.
  EXPECT_EQ(push.Recovery(0.8, 0.3, 0.4).knee, 0.0);
  EXPECT_EQ(push.Recovery(0.4, 0.3, 0.0).lean, 0.0);
  StartPush off = push;
  off.recovery = 0.0;
  EXPECT_EQ(off.Recovery(0.4, 0.3, 0.4).knee, 0.0);
  EXPECT_EQ(off.Recovery(0.4, 0.3, 0.4).lean, 0.0);
}

TEST(StartPushTest, AGaitsOwnRecoveryReplacesTheEpisodesAtAnySpeed) {
  const StartPush episode{.gain = 2.5, .phase = 0.5, .max_speed = 0.75, .recovery = 1.0};
  EXPECT_EQ(WithGaitStartPush(episode, {}).recovery, 1.0);
  const StartPush own = WithGaitStartPush(episode, {.recovery = 0.5});
  EXPECT_EQ(own.recovery, 0.5);
  EXPECT_EQ(own.gain, 2.5);
  // Above the episode's 0.75 m/s: e = 0.25, 0.5 x 2.5 x 0.25.
  EXPECT_DOUBLE_EQ(own.Recovery(1.0, 0.3, 0.4).knee, 0.3125);
}

}  // namespace
}  // namespace ramone::control

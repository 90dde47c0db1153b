#include "control/hzd_controller.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "control/gait_design.h"
#include "control/gait_library.h"
#include "sim/model_params.h"

namespace ramone::control {
namespace {

// Fake sensors: the robot exactly on the gait's references at phase s, leg 0 in stance with
// its foot at x = 0, moving at `speed`, motors at rest at the joint angles.
Sensors OnReference(const Gait& g, double s, double speed, int stance = 0) {
  Sensors x;
  x.q.x = g.hip_offset_start + s * g.step_length;
  x.q.y = 0.43;
  x.q.pitch = g.pitch;
  x.q_dot.x = speed;
  const int sw = 1 - stance;
  x.q.joint[sim::ActuatorIndex(stance, sim::kHip)] = g.stance_hip.Value(s);
  x.q.joint[sim::ActuatorIndex(stance, sim::kKnee)] = g.stance_knee.Value(s);
  x.q.joint[sim::ActuatorIndex(sw, sim::kHip)] = g.swing_hip.Value(s);
  x.q.joint[sim::ActuatorIndex(sw, sim::kKnee)] = g.swing_knee.Value(s);
  x.motor = x.q.joint;
  x.foot[stance] = {0.0, 0.0282};
  x.foot[sw] = {x.q.x - 0.1, 0.05};
  x.contact[stance] = true;
  return x;
}

// The first step's end: the swing foot (leg 1) lands a step ahead at s = 1, `time` s in.
Sensors FirstTouchdown(const Gait& g, double time) {
  Sensors x = OnReference(g, 1.0, 0.4);
  x.time = time;
  x.contact[1] = true;
  x.foot[1] = {g.step_length, 0.0282};
  return x;
}

// The second step at phase s, `time` s in: leg 1 in stance where it landed, leg 0's foot in the
// air `behind` m behind the hip.
Sensors SecondStep(const Gait& g, double s, double time, double behind) {
  Sensors y = OnReference(g, s, 0.0, 1);
  y.foot[1] = {g.step_length, 0.0282};
  y.q.x += g.step_length;
  y.foot[0] = {y.q.x - behind, 0.05};
  y.time = time;
  return y;
}

class HzdControllerTest : public ::testing::Test {
 protected:
  sim::ModelParams model;
  Gait gait = GaitFromProto(DesignGait(model, DefaultDesign(0.4), 0.4));
};

TEST_F(HzdControllerTest, PhaseIsTheNormalisedHipOffset) {
  HzdController c(model, gait, {0.0, 0.0, 100.0, 100.0}, 0.4);
  c.Reset(OnReference(gait, 0.0, 0.4), 0);
  sim::ActuatorArray u{};
  for (double s : {0.0, 0.3, 0.8}) {
    EXPECT_FALSE(c.Update(OnReference(gait, s, 0.4), &u));
    EXPECT_NEAR(c.phase(), s, 1e-12);
  }
}

TEST_F(HzdControllerTest, OnTheReferenceOnlyTheRateTermActs) {
  // Motors exactly at the references and moving at the reference rates: u = 0.
  HzdController c(model, gait, {0.0, 0.0, 100.0, 100.0}, 0.4);
  Sensors x = OnReference(gait, 0.0, 0.4);
  c.Reset(x, 0);
  x = OnReference(gait, 0.4, 0.4);
  const double s_dot = 0.4 / gait.step_length;
  x.motor_rate[0] = gait.stance_hip.Derivative(0.4) * s_dot;
  x.motor_rate[1] = gait.stance_knee.Derivative(0.4) * s_dot;
  x.motor_rate[2] = gait.swing_hip.Derivative(0.4) * s_dot;
  x.motor_rate[3] = gait.swing_knee.Derivative(0.4) * s_dot;
  sim::ActuatorArray u{};
  c.Update(x, &u);
  for (double ui : u) EXPECT_NEAR(ui, 0.0, 1e-9);
}

TEST_F(HzdControllerTest, ProportionalGainsActOnTheirJoints) {
  HzdController c(model, gait, {0.0, 0.0, 150.0, 60.0}, 0.4);
  Sensors x = OnReference(gait, 0.5, 0.0);
  c.Reset(OnReference(gait, 0.0, 0.0), 0);
  x.motor[0] -= 0.01;  // stance hip 0.01 rad behind its reference
  x.motor[3] += 0.02;  // swing knee 0.02 rad ahead
  sim::ActuatorArray u{};
  c.Update(x, &u);
  EXPECT_NEAR(u[0], 150.0 * 0.01, 1e-9);
  EXPECT_NEAR(u[1], 0.0, 1e-9);
  EXPECT_NEAR(u[3], -60.0 * 0.02, 1e-9);
}

TEST_F(HzdControllerTest, FootClearanceFlexesTheSwingKnee) {
  sim::ActuatorArray u0{}, u1{};
  const Sensors x = OnReference(gait, 2.0 / 3.0, 0.0);
  HzdController plain(model, gait, {0.0, 0.0, 100.0, 100.0}, 0.4);
  plain.Reset(OnReference(gait, 0.0, 0.0), 0);
  plain.Update(x, &u0);
  HzdController lifted(model, gait, {0.2, 0.0, 100.0, 100.0}, 0.4);
  lifted.Reset(OnReference(gait, 0.0, 0.0), 0);
  lifted.Update(x, &u1);
  // At the bump's peak the swing knee reference is 0.2 rad more bent (negative).
  EXPECT_NEAR(u1[3] - u0[3], -100.0 * 0.2, 1e-9);
  EXPECT_NEAR(u1[0] - u0[0], 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(HzdController::ClearanceBump(0.0), 0.0);
  EXPECT_DOUBLE_EQ(HzdController::ClearanceBump(1.0), 0.0);
  EXPECT_NEAR(HzdController::ClearanceBump(2.0 / 3.0), 1.0, 1e-12);
}

TEST_F(HzdControllerTest, TouchdownSwapsLegsAndFootPlacementFollowsSpeedError) {
  const Gains g{0.0, 0.5, 100.0, 100.0};
  HzdController c(model, gait, g, 0.4);
  Sensors x = OnReference(gait, 0.0, 0.4);
  x.time = 0.0;
  c.Reset(x, 0);
  sim::ActuatorArray u{};
  // Early swing contact (s < touchdown_phase) is not a touchdown.
  x = OnReference(gait, 0.3, 0.4);
  x.time = 0.2;
  x.contact[1] = true;
  x.foot[1] = {0.1, 0.0282};
  EXPECT_FALSE(c.Update(x, &u));
  // The swing foot lands ahead at s = 1 after 0.5 s: the step's speed is L / 0.5 s.
  EXPECT_TRUE(c.Update(FirstTouchdown(gait, 0.5), &u));
  EXPECT_EQ(c.stance_leg(), 1);
  EXPECT_NEAR(c.last_step_speed(), gait.step_length / 0.5, 1e-12);
  EXPECT_NEAR(c.phase(), 0.0, 1e-9);
  // In the new step, leg 0 swings; at s = 1 its hip reference is offset by k_fp (v - v_des).
  c.Update(SecondStep(gait, 1.0, 0.9, 0.05), &u);
  const double offset = 0.5 * (gait.step_length / 0.5 - 0.4);
  EXPECT_NEAR(u[sim::ActuatorIndex(0, sim::kHip)], 100.0 * offset, 1e-6);
}

// FOOT_PLACEMENT_THIS_STEP: no correction in the first step, the last step's speed for the
// first min_step_time_s of a step, then the mean speed of the step under way.
TEST_F(HzdControllerTest, ThisStepsFootPlacementCorrectsTheStepUnderWay) {
  const Gains g{0.0, 0.5, 100.0, 100.0};
  HzdController c(
      model, gait, g, 0.4,
      {.start_push = {}, .foot_placement = pb::FOOT_PLACEMENT_THIS_STEP, .min_step_time_s = 0.05});
  HzdController uncorrected(model, gait, {0.0, 0.0, 100.0, 100.0}, 0.4);
  Sensors x = OnReference(gait, 0.0, 0.4);
  c.Reset(x, 0);
  uncorrected.Reset(x, 0);
  sim::ActuatorArray u{}, u0{};
  // Mid-way through the first step, 0.25 s in at a mean of L / 0.25 s, the swing hip's
  // command is that of k_fp = 0.
  x = OnReference(gait, 0.5, 0.4);
  x.time = 0.25;
  c.Update(x, &u);
  uncorrected.Update(x, &u0);
  EXPECT_NEAR(u[sim::ActuatorIndex(1, sim::kHip)], u0[sim::ActuatorIndex(1, sim::kHip)], 1e-9);
  ASSERT_TRUE(c.Update(FirstTouchdown(gait, 0.5), &u));
  const double last = gait.step_length / 0.5;
  // 0.02 s into the second step (< min_step_time_s): the first step's speed.
  c.Update(SecondStep(gait, 0.1, 0.52, 0.05), &u);
  EXPECT_NEAR(u[sim::ActuatorIndex(0, sim::kHip)], 100.0 * 0.5 * (last - 0.4) * 0.1, 1e-6);
  // At its end, 0.4 s in after a step length: this step's mean, L / 0.4 s.
  c.Update(SecondStep(gait, 1.0, 0.9, 0.05), &u);
  EXPECT_NEAR(u[sim::ActuatorIndex(0, sim::kHip)], 100.0 * 0.5 * (gait.step_length / 0.4 - 0.4),
              1e-6);
  // Above foot_placement_max_speed, the last step's speed all through.
  HzdController above(model, gait, g, 0.4,
                      {.start_push = {},
                       .foot_placement = pb::FOOT_PLACEMENT_THIS_STEP,
                       .foot_placement_max_speed = 0.3});
  above.Reset(OnReference(gait, 0.0, 0.4), 0);
  ASSERT_TRUE(above.Update(FirstTouchdown(gait, 0.5), &u));
  above.Update(SecondStep(gait, 1.0, 0.9, 0.05), &u);
  EXPECT_NEAR(u[sim::ActuatorIndex(0, sim::kHip)], 100.0 * 0.5 * (last - 0.4), 1e-6);
}

TEST_F(HzdControllerTest, TheStartLeanMovesThePitchTargetForwardInTheFirstStepOnly) {
  // A start at half the orbit's speed: deficit d = 0.5, lean amplitude 0.8 x 0.5 = 0.4 rad,
  // fading to nothing by phase 0.5. Knee push off.
  const double slow = 0.5 * gait.initial.body_vx();
  const ControllerParams leaning{.start_push = {.phase = 0.5, .max_speed = 1.0, .lean = 0.8}};
  HzdController plain(model, gait, {0.0, 0.0, 100.0, 100.0}, 0.4);
  HzdController leaned(model, gait, {0.0, 0.0, 100.0, 100.0}, 0.4, leaning);
  plain.Reset(OnReference(gait, 0.0, slow), 0);
  leaned.Reset(OnReference(gait, 0.0, slow), 0);
  sim::ActuatorArray u0{}, u1{};
  for (double s : {0.0, 0.25, 0.6}) {
    const Sensors x = OnReference(gait, s, 0.0);
    plain.Update(x, &u0);
    leaned.Update(x, &u1);
    // The body at the gait's pitch is behind the leaned target: the stance hip reference rises by
    // the lean (it pitches the body forward), the swing hip's falls by it (the swing leg keeps
    // its angle to a body at the target); the knees are untouched.
    const double lean = s < 0.5 ? 0.4 * (1.0 - s / 0.5) : 0.0;
    EXPECT_NEAR(u1[sim::ActuatorIndex(0, sim::kHip)] - u0[sim::ActuatorIndex(0, sim::kHip)],
                100.0 * lean, 1e-9)
        << "s = " << s;
    EXPECT_NEAR(u1[sim::ActuatorIndex(1, sim::kHip)] - u0[sim::ActuatorIndex(1, sim::kHip)],
                -100.0 * lean, 1e-9)
        << "s = " << s;
    EXPECT_NEAR(u1[sim::ActuatorIndex(0, sim::kKnee)], u0[sim::ActuatorIndex(0, sim::kKnee)],
                1e-12);
    EXPECT_NEAR(u1[sim::ActuatorIndex(1, sim::kKnee)], u0[sim::ActuatorIndex(1, sim::kKnee)],
                1e-12);
  }
  // On the orbit's own speed there is no deficit and no lean.
  HzdController on_orbit(model, gait, {0.0, 0.0, 100.0, 100.0}, 0.4, leaning);
  on_orbit.Reset(OnReference(gait, 0.0, gait.initial.body_vx()), 0);
  plain.Reset(OnReference(gait, 0.0, gait.initial.body_vx()), 0);
  plain.Update(OnReference(gait, 0.1, 0.0), &u0);
  on_orbit.Update(OnReference(gait, 0.1, 0.0), &u1);
  for (int i = 0; i < sim::kNumActuators; ++i) EXPECT_EQ(u1[i], u0[i]);
}

TEST_F(HzdControllerTest, AStepTakenOverMidWayHasNoStartLean) {
  // The standing start's hand-over: Reset with p_td, slower than the orbit. The knee push still
  // acts; the lean does not.
  const ControllerParams leaning{.start_push = {.phase = 1.0, .max_speed = 1.0, .lean = 0.8}};
  HzdController plain(model, gait, {0.0, 0.0, 100.0, 100.0}, 0.4);
  HzdController leaned(model, gait, {0.0, 0.0, 100.0, 100.0}, 0.4, leaning);
  const Sensors handover = OnReference(gait, 0.3, 0.0);
  plain.Reset(handover, 0, gait.hip_offset_start);
  leaned.Reset(handover, 0, gait.hip_offset_start);
  sim::ActuatorArray u0{}, u1{};
  plain.Update(OnReference(gait, 0.4, 0.0), &u0);
  leaned.Update(OnReference(gait, 0.4, 0.0), &u1);
  for (int i = 0; i < sim::kNumActuators; ++i) EXPECT_EQ(u1[i], u0[i]) << "actuator " << i;
}

TEST_F(HzdControllerTest, TheStartLeanEndsAtTheFirstTouchdown) {
  const ControllerParams leaning{.start_push = {.phase = 1.0, .max_speed = 1.0, .lean = 0.8}};
  HzdController plain(model, gait, {0.0, 0.0, 100.0, 100.0}, 0.4);
  HzdController leaned(model, gait, {0.0, 0.0, 100.0, 100.0}, 0.4, leaning);
  const Sensors start = OnReference(gait, 0.0, 0.0);
  plain.Reset(start, 0);
  leaned.Reset(start, 0);
  sim::ActuatorArray u0{}, u1{};
  ASSERT_TRUE(plain.Update(FirstTouchdown(gait, 0.5), &u0));
  ASSERT_TRUE(leaned.Update(FirstTouchdown(gait, 0.5), &u1));
  // The next step, early (where a phase-1 lean would still act in the first step).
  const Sensors y = SecondStep(gait, 0.2, 0.7, 0.1);
  plain.Update(y, &u0);
  leaned.Update(y, &u1);
  for (int i = 0; i < sim::kNumActuators; ++i) EXPECT_EQ(u1[i], u0[i]) << "actuator " << i;
}

TEST_F(HzdControllerTest, TheStepRecoveryPushesASlowStepAndBrakesAFastOne) {
  // Knee push 2, lean 0.8, recovery 0.5, fading by phase 0.5. The first step starts on the orbit
  // (no start push); each touchdown's speed sets the next step's push and lean.
  const ControllerParams recovering{
      .start_push = {.gain = 2.0, .phase = 0.5, .max_speed = 1.0, .lean = 0.8, .recovery = 0.5}};
  const double orbit = gait.initial.body_vx();
  for (const double ratio : {0.8, 1.1, 1.0}) {
    HzdController plain(model, gait, {0.0, 0.0, 100.0, 100.0}, 0.4);
    HzdController recovered(model, gait, {0.0, 0.0, 100.0, 100.0}, 0.4, recovering);
    const Sensors start = OnReference(gait, 0.0, orbit);
    plain.Reset(start, 0);
    recovered.Reset(start, 0);
    sim::ActuatorArray u0{}, u1{};
    // In the first step, on the orbit's speed, the two agree.
    plain.Update(OnReference(gait, 0.2, orbit), &u0);
    recovered.Update(OnReference(gait, 0.2, orbit), &u1);
    for (int i = 0; i < sim::kNumActuators; ++i) EXPECT_EQ(u1[i], u0[i]) << "actuator " << i;
    Sensors td = FirstTouchdown(gait, 0.5);
    td.q_dot.x = ratio * orbit;
    ASSERT_TRUE(plain.Update(td, &u0));
    ASSERT_TRUE(recovered.Update(td, &u1));
    // e = 1 - ratio: +0.2 (slow) or -0.1 (fast); at s = 0.2 the parts are at 1 - 0.2 / 0.5.
    const double e = 1.0 - ratio, fade = 1.0 - 0.2 / 0.5;
    const Sensors y = SecondStep(gait, 0.2, 0.7, 0.1);
    plain.Update(y, &u0);
    recovered.Update(y, &u1);
    // Leg 1 is in stance, leg 0 swings: the swing knee extends by the knee part, the stance hip
    // leans the body forward by the lean part (negative e: flexes and leans back).
    EXPECT_NEAR(u1[sim::ActuatorIndex(0, sim::kKnee)] - u0[sim::ActuatorIndex(0, sim::kKnee)],
                100.0 * 0.5 * 2.0 * e * fade, 1e-9)
        << "ratio " << ratio;
    EXPECT_NEAR(u1[sim::ActuatorIndex(1, sim::kHip)] - u0[sim::ActuatorIndex(1, sim::kHip)],
                100.0 * 0.5 * 0.8 * e * fade, 1e-9)
        << "ratio " << ratio;
    EXPECT_NEAR(u1[sim::ActuatorIndex(1, sim::kKnee)], u0[sim::ActuatorIndex(1, sim::kKnee)],
                1e-12);
  }
}

}  // namespace
}  // namespace ramone::control

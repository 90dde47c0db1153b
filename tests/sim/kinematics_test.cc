#include "sim/kinematics.h"

#include <gtest/gtest.h>

#include <cmath>

namespace ramone::sim {
namespace {

TEST(KinematicsTest, StraightLegsHangBelowTheHip) {
  const ModelParams p;
  Configuration q;
  q.x = 0.3;
  q.y = 1.0;
  const auto feet = FootCentres(p, q);
  for (const Vec2& f : feet) {
    EXPECT_NEAR(f.x, 0.3, 1e-12);
    EXPECT_NEAR(f.y, 1.0 - p.thigh_length - p.shank_length, 1e-12);
  }
}

TEST(KinematicsTest, AnglesFollowTheDocumentedSigns) {
  const ModelParams p;
  Configuration q;
  q.joint[ActuatorIndex(0, kHip)] = 0.5;    // leg 0 swings forward
  q.joint[ActuatorIndex(1, kKnee)] = -0.5;  // leg 1's knee bends: foot behind the thigh line
  const LegPoints leg0 = LegGeometry(p, q, 0);
  const LegPoints leg1 = LegGeometry(p, q, 1);
  EXPECT_GT(leg0.foot.x, 0.0);
  EXPECT_NEAR(leg0.knee.x, p.thigh_length * std::sin(0.5), 1e-12);
  EXPECT_NEAR(leg1.knee.x, 0.0, 1e-12);
  EXPECT_NEAR(leg1.foot.x, -p.shank_length * std::sin(0.5), 1e-12);
  // Positive pitch leans the main body backwards: its COM moves to -x.
  q = Configuration{};
  q.pitch = 0.2;
  const auto bodies = BodyStates(p, q, Configuration{});
  EXPECT_NEAR(bodies[kMainBodyIndex].position.x, -p.main_body_com_above_hip * std::sin(0.2), 1e-12);
  // and, with hip angles 0, carries the legs along: feet move forward.
  EXPECT_GT(FootCentres(p, q)[0].x, 0.0);
}

TEST(KinematicsTest, FootOnGroundHeight) {
  const ModelParams p;
  Configuration q;
  q.pitch = 0.1;
  q.joint = {0.3, -0.6, -0.2, -0.3};
  q.y = HipHeightForFootOnGround(p, q, 1);
  EXPECT_NEAR(FootCentres(p, q)[1].y, p.foot_radius, 1e-12);
}

TEST(KinematicsTest, InverseKinematicsReproducesTheFoot) {
  const ModelParams p;
  Configuration q{0.1, 0.45, 0.15, {0.3, -0.7, -0.4, -0.2}};
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const Vec2 foot = FootCentres(p, q)[leg];
    double hip = 0.0;
    double knee = 0.0;
    ASSERT_TRUE(LegAnglesForFoot(p, q, foot, &hip, &knee));
    EXPECT_NEAR(hip, q.joint[ActuatorIndex(leg, kHip)], 1e-9) << leg;
    EXPECT_NEAR(knee, q.joint[ActuatorIndex(leg, kKnee)], 1e-9) << leg;
  }
  double hip = 7.0;
  double knee = 7.0;
  EXPECT_FALSE(LegAnglesForFoot(p, q, Vec2{q.x, q.y - 0.5}, &hip, &knee));
  EXPECT_EQ(hip, 7.0);
}

TEST(KinematicsTest, BodyVelocitiesAreTimeDerivativesOfPositions) {
  const ModelParams p;
  Configuration q{0.1, 0.5, 0.2, {0.3, -0.6, -0.2, -0.3}};
  Configuration qd{0.4, -0.2, 0.7, {1.1, -2.0, 0.5, 1.5}};
  const double dt = 1e-6;
  Configuration q2 = q;
  q2.x += qd.x * dt;
  q2.y += qd.y * dt;
  q2.pitch += qd.pitch * dt;
  for (int i = 0; i < kNumActuators; ++i) q2.joint[i] += qd.joint[i] * dt;
  const auto b1 = BodyStates(p, q, qd);
  const auto b2 = BodyStates(p, q2, qd);
  for (int i = 0; i < kNumBodies; ++i) {
    EXPECT_NEAR((b2[i].position.x - b1[i].position.x) / dt, b1[i].velocity.x, 1e-5) << i;
    EXPECT_NEAR((b2[i].position.y - b1[i].position.y) / dt, b1[i].velocity.y, 1e-5) << i;
    EXPECT_NEAR((b2[i].angle - b1[i].angle) / dt, b1[i].angular_velocity, 1e-5) << i;
  }
}

TEST(KinematicsTest, TotalMassCentreOfTheStraightRobot) {
  const ModelParams p;
  EXPECT_NEAR(p.total_mass(), 10.5, 1e-9);
  Configuration q;
  const Vec2 com = CentreOfMass(p, q);
  const double expected =
      (p.main_body_mass * p.main_body_com_above_hip - 2.0 * p.thigh_mass * p.thigh_com_below_hip -
       2.0 * p.shank_mass * (p.thigh_length + p.shank_com_below_knee)) /
      p.total_mass();
  EXPECT_NEAR(com.x, 0.0, 1e-12);
  EXPECT_NEAR(com.y, expected, 1e-12);
}

}  // namespace
}  // namespace ramone::sim

#include "sim/state.h"

#include <gtest/gtest.h>

namespace ramone::sim {
namespace {

TEST(StateTest, ActuatorOrderIsLegMajor) {
  EXPECT_EQ(ActuatorIndex(0, kHip), 0);
  EXPECT_EQ(ActuatorIndex(0, kKnee), 1);
  EXPECT_EQ(ActuatorIndex(1, kHip), 2);
  EXPECT_EQ(ActuatorIndex(1, kKnee), 3);
}

TEST(StateTest, MotorsStartAtTheJointsPlusPreDeflection) {
  Configuration q{0.0, 0.5, 0.1, {0.2, -0.3, -0.1, -0.6}};
  Configuration qd{0.3, 0.0, 0.0, {1.0, 2.0, 3.0, 4.0}};
  const RobotState s = RobotState::WithMotorsAtJoints(q, qd, {0.0, 0.05, 0.0, -0.05});
  EXPECT_DOUBLE_EQ(s.motor[0], 0.2);
  EXPECT_DOUBLE_EQ(s.motor[1], -0.25);
  EXPECT_DOUBLE_EQ(s.motor[3], -0.65);
  EXPECT_EQ(s.motor_rate, qd.joint);
  EXPECT_DOUBLE_EQ(s.q_dot.x, 0.3);
}

TEST(StateTest, BodyNames) {
  EXPECT_STREQ(BodyName(Body::kMainBody), "main body");
  EXPECT_STREQ(BodyName(Body::kShank1), "shank 1");
}

}  // namespace
}  // namespace ramone::sim

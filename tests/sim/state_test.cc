#include "sim/state.h"

#include <gtest/gtest.h>

#include <stdexcept>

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

TEST(StateTest, ProtoRoundTrip) {
  RobotState s = RobotState::WithMotorsAtJoints(Configuration{0.1, 0.5, 0.2, {1, 2, 3, 4}},
                                                Configuration{0.3, 0.4, 0.5, {5, 6, 7, 8}},
                                                {0.1, 0.2, 0.3, 0.4});
  s.motor_rate[2] = 9.0;
  const RobotState r = FromProto(ToProto(s));
  EXPECT_DOUBLE_EQ(r.q.pitch, 0.2);
  EXPECT_DOUBLE_EQ(r.q_dot.y, 0.4);
  EXPECT_EQ(r.q.joint, s.q.joint);
  EXPECT_EQ(r.q_dot.joint, s.q_dot.joint);
  EXPECT_EQ(r.motor, s.motor);
  EXPECT_EQ(r.motor_rate, s.motor_rate);
}

TEST(StateTest, ProtoWithWrongCountNamesTheField) {
  pb::RobotState m = ToProto(RobotState{});
  m.add_motor_rate(1.0);
  try {
    FromProto(m);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("motor_rate"), std::string::npos) << e.what();
  }
}

TEST(StateTest, BodyNames) {
  EXPECT_STREQ(BodyName(Body::kMainBody), "main body");
  EXPECT_STREQ(BodyName(Body::kShank1), "shank 1");
}

}  // namespace
}  // namespace ramone::sim

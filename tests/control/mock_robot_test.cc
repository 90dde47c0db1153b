#include "control/mock_robot.h"

#include <gtest/gtest.h>

namespace ramone::control {
namespace {

TEST(MockRobotTest, FollowsTheLifeCycle) {
  MockRobot robot(0.002, 2.0);
  Sensors s;
  EXPECT_EQ(robot.Enable().code, StatusCode::kNotReady);
  ASSERT_TRUE(robot.Init().ok());
  EXPECT_EQ(robot.Read(&s).code, StatusCode::kNotReady);
  EXPECT_EQ(robot.Write({}).code, StatusCode::kNotReady);
  ASSERT_TRUE(robot.Enable().ok());
  ASSERT_TRUE(robot.Read(&s).ok());
  EXPECT_TRUE(robot.Disable().ok());
  EXPECT_TRUE(robot.Disable().ok());  // idempotent
  EXPECT_EQ(robot.disables(), 2);
  EXPECT_EQ(robot.Read(&s).code, StatusCode::kNotReady);
}

TEST(MockRobotTest, CopiesCommandsIntoCurrentsAndAdvancesTime) {
  MockRobot robot(0.002, 2.0);
  robot.on_write = [](MockRobot* m) { m->state.q.x += 0.01; };
  ASSERT_TRUE(robot.Init().ok());
  ASSERT_TRUE(robot.Enable().ok());
  Commands c;
  c.torque = {1.0, -2.0, 3.0, 4.0};
  ASSERT_TRUE(robot.Write(c).ok());
  ASSERT_TRUE(robot.Write(c).ok());
  Sensors s;
  ASSERT_TRUE(robot.Read(&s).ok());
  EXPECT_DOUBLE_EQ(s.time, 0.004);
  EXPECT_DOUBLE_EQ(s.q.x, 0.02);
  EXPECT_DOUBLE_EQ(s.current[1], -1.0);
  EXPECT_DOUBLE_EQ(s.current[3], 2.0);
  ASSERT_EQ(robot.written().size(), 2u);
  EXPECT_EQ(robot.written()[1].torque[2], 3.0);
}

TEST(MockRobotTest, InjectedFailuresPersist) {
  MockRobot robot;
  robot.fail_write_at = 2;
  robot.fail_status = {StatusCode::kFault, "estop"};
  ASSERT_TRUE(robot.Init().ok());
  ASSERT_TRUE(robot.Enable().ok());
  EXPECT_TRUE(robot.Write({}).ok());
  EXPECT_EQ(robot.Write({}).code, StatusCode::kFault);
  EXPECT_EQ(robot.Write({}).code, StatusCode::kFault);
  EXPECT_EQ(robot.written().size(), 1u);
}

}  // namespace
}  // namespace ramone::control

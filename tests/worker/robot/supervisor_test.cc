#include "worker/robot/supervisor.h"

#include <gtest/gtest.h>

#include <atomic>

#include "control/drive_electrics.h"
#include "control/mock_robot.h"
#include "sim/standing.h"

namespace ramone::robot {
namespace {

using control::MockRobot;
using control::StatusCode;

class SupervisorTest : public ::testing::Test {
 protected:
  sim::ModelParams model;
  MockRobot robot{0.001};
  std::atomic<bool> estop{false};
  std::array<double, 4> kt{};
  void SetUp() override {
    for (int i = 0; i < 4; ++i) {
      kt[i] = control::TorqueConstant(control::ActuatorOf(model, i), 48.0);
    }
    robot.state.q = sim::StandingPose(model, 0.2, -0.4);
    ASSERT_TRUE(robot.Init().ok());
  }
  SafetySupervisor Make() { return SafetySupervisor(&robot, model, SafetyLimits{}, &estop, kt); }
  // Runs n good periods with a non-zero command.
  void Run(SafetySupervisor* s, int n) {
    control::Commands c;
    c.torque = {1.0, 1.0, 1.0, 1.0};
    control::Sensors x;
    for (int i = 0; i < n; ++i) {
      ASSERT_TRUE(s->Read(&x).ok());
      ASSERT_TRUE(s->Write(c).ok());
    }
  }
};

// A joint past its range: the same Read writes zero torque and disables the motors, and the
// trial cannot go on.
TEST_F(SupervisorTest, JointLimitStopsTheMotorsAtOnce) {
  SafetySupervisor s = Make();
  ASSERT_TRUE(s.Enable().ok());
  Run(&s, 5);
  robot.state.q.joint[1] = model.knee_max + 0.2;
  control::Sensors x;
  const control::Status st = s.Read(&x);
  EXPECT_EQ(st.code, StatusCode::kFault);
  EXPECT_FALSE(robot.enabled());
  ASSERT_EQ(robot.written().size(), 6u);
  EXPECT_EQ(robot.written().back().torque, (sim::ActuatorArray{0, 0, 0, 0}));
  ASSERT_EQ(s.events().size(), 1u);
  EXPECT_EQ(s.events()[0].kind, SafetyEventKind::kJointLimit);
  EXPECT_EQ(s.events()[0].actuator, 1);
  EXPECT_TRUE(s.stopped());
  // Later calls fail without reaching the robot; a new Enable starts a new trial.
  EXPECT_EQ(s.Write({}).code, StatusCode::kFault);
  EXPECT_EQ(s.Read(&x).code, StatusCode::kFault);
  EXPECT_EQ(robot.written().size(), 6u);
  robot.state.q.joint[1] = -0.4;
  ASSERT_TRUE(s.Enable().ok());
  EXPECT_FALSE(s.stopped());
  EXPECT_TRUE(s.events().empty());
}

TEST_F(SupervisorTest, CurrentAndPitchLimits) {
  SafetySupervisor s = Make();
  ASSERT_TRUE(s.Enable().ok());
  control::Sensors x;
  robot.state.current[2] = 1.3 * model.hip.torque_limit() / kt[2];
  EXPECT_EQ(s.Read(&x).code, StatusCode::kFault);
  ASSERT_EQ(s.events().size(), 1u);
  EXPECT_EQ(s.events()[0].kind, SafetyEventKind::kCurrentLimit);
  EXPECT_EQ(s.events()[0].actuator, 2);
  robot.state.current[2] = 0.0;
  robot.state.q.pitch = 1.3;
  ASSERT_TRUE(s.Enable().ok());
  EXPECT_EQ(s.Read(&x).code, StatusCode::kFault);
  EXPECT_EQ(s.events()[0].kind, SafetyEventKind::kPitchLimit);
  EXPECT_FALSE(robot.enabled());
}

// The link's timeout is the watchdog: motors off, the status passed on (the episode aborts).
TEST_F(SupervisorTest, WatchdogStopsTheMotors) {
  SafetySupervisor s = Make();
  ASSERT_TRUE(s.Enable().ok());
  Run(&s, 3);
  robot.fail_read_at = robot.reads() + 1;
  control::Sensors x;
  EXPECT_EQ(s.Read(&x).code, StatusCode::kTimeout);
  EXPECT_EQ(s.events().at(0).kind, SafetyEventKind::kWatchdog);
  EXPECT_FALSE(robot.enabled());
  EXPECT_EQ(robot.written().back().torque, (sim::ActuatorArray{0, 0, 0, 0}));
}

// The emergency-stop flag (a signal handler or a key sets it) stops at the next Read, and an
// engaged stop refuses Enable.
TEST_F(SupervisorTest, EmergencyStop) {
  SafetySupervisor s = Make();
  ASSERT_TRUE(s.Enable().ok());
  Run(&s, 2);
  estop = true;
  control::Sensors x;
  EXPECT_EQ(s.Read(&x).code, StatusCode::kFault);
  EXPECT_EQ(s.events().at(0).kind, SafetyEventKind::kEmergencyStop);
  EXPECT_FALSE(robot.enabled());
  EXPECT_EQ(s.Enable().code, StatusCode::kFault);
  EXPECT_FALSE(robot.enabled());
}

// Commands above the motors' torque limit are clipped to it and recorded once.
TEST_F(SupervisorTest, CommandsAreClippedToTheLimit) {
  SafetySupervisor s = Make();
  ASSERT_TRUE(s.Enable().ok());
  control::Sensors x;
  ASSERT_TRUE(s.Read(&x).ok());
  control::Commands c;
  c.torque = {100.0, -3.0, -100.0, 0.0};
  ASSERT_TRUE(s.Write(c).ok());
  ASSERT_TRUE(s.Write(c).ok());
  EXPECT_DOUBLE_EQ(robot.written().back().torque[0], model.hip.torque_limit());
  EXPECT_DOUBLE_EQ(robot.written().back().torque[1], -3.0);
  EXPECT_DOUBLE_EQ(robot.written().back().torque[2], -model.hip.torque_limit());
  EXPECT_EQ(s.events().size(), 2u);  // motors 0 and 2, once each
  EXPECT_FALSE(s.stopped());
}

}  // namespace
}  // namespace ramone::robot

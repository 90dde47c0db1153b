#include "control/sim_robot.h"

#include <gtest/gtest.h>

#include <stdexcept>

#include "control/drive_electrics.h"
#include "sim/standing.h"

namespace ramone::control {
namespace {

class SimRobotTest : public ::testing::Test {
 protected:
  sim::Simulation sim{sim::ModelParams{}};
  void Stand() {
    sim.Reset(sim::RobotState::WithMotorsAtJoints(sim::StandingPose(sim.params(), 0.2, -0.4),
                                                  sim::Configuration{}));
  }
};

TEST_F(SimRobotTest, RejectsBadSettingsAndCallsOutOfOrder) {
  EXPECT_THROW(SimRobot(&sim, 0), std::invalid_argument);
  EXPECT_THROW(SimRobot(&sim, 1, 0.0), std::invalid_argument);
  SimRobot robot(&sim);
  Sensors s;
  EXPECT_EQ(robot.Enable().code, StatusCode::kNotReady);
  ASSERT_TRUE(robot.Init().ok());
  EXPECT_EQ(robot.Read(&s).code, StatusCode::kNotReady);
  EXPECT_EQ(robot.Write({}).code, StatusCode::kNotReady);
}

// Readings are the model's, exactly; currents are of the torque the motors applied after
// their limits; the power is the model's P_el and the bus current carries it.
TEST_F(SimRobotTest, ReadsTheModelExactly) {
  Stand();
  SimRobot robot(&sim);
  ASSERT_TRUE(robot.Init().ok());
  ASSERT_TRUE(robot.Enable().ok());
  Commands c;
  c.torque = {100.0, -3.0, 2.0, 0.5};  // the first is clipped by the motor's limit
  ASSERT_TRUE(robot.Write(c).ok());
  Sensors s;
  ASSERT_TRUE(robot.Read(&s).ok());
  const sim::Sensors& m = sim.sensors();
  EXPECT_EQ(s.time, m.time);
  EXPECT_EQ(s.q.x, m.q.x);
  EXPECT_EQ(s.q.pitch, m.q.pitch);
  EXPECT_EQ(s.q_dot.joint[2], m.q_dot.joint[2]);
  EXPECT_EQ(s.motor_rate[1], m.motor_rate[1]);
  for (int leg = 0; leg < 2; ++leg) {
    EXPECT_EQ(s.contact[leg], m.contact[leg].touching);
    EXPECT_EQ(s.foot[leg].x, m.foot[leg].x);
  }
  const double v = kNominalBusVoltage;
  EXPECT_LT(m.motor_torque[0], 100.0);
  EXPECT_DOUBLE_EQ(s.current[0], m.motor_torque[0] / TorqueConstant(sim.params().hip, v));
  EXPECT_DOUBLE_EQ(s.current[1], -3.0 / TorqueConstant(sim.params().knee, v));
  EXPECT_EQ(s.electrical_power, m.electrical_power > 0.0 ? m.electrical_power : 0.0);
  EXPECT_GT(s.electrical_power, 0.0);
  EXPECT_DOUBLE_EQ(s.bus_current * s.bus_voltage, s.electrical_power);
  EXPECT_NEAR(DrivePower(sim.params(), v, s.current, s.motor_rate), m.electrical_power,
              1e-9 * m.electrical_power);
  EXPECT_FALSE(s.illegal_contact);
  EXPECT_FALSE(s.non_finite);
}

// Two physics steps per period: one Write advances the model by 1 ms, and the power is the
// mean of the two steps' positive power.
TEST_F(SimRobotTest, StepsPerPeriod) {
  Stand();
  SimRobot robot(&sim, 2);
  EXPECT_DOUBLE_EQ(robot.period(), 2 * sim.params().time_step);
  ASSERT_TRUE(robot.Init().ok());
  ASSERT_TRUE(robot.Enable().ok());
  Commands c;
  c.torque = {5.0, 5.0, 5.0, 5.0};
  const double e0 = sim.energy();
  ASSERT_TRUE(robot.Write(c).ok());
  Sensors s;
  ASSERT_TRUE(robot.Read(&s).ok());
  EXPECT_DOUBLE_EQ(s.time, 0.001);
  EXPECT_NEAR(s.electrical_power * robot.period(), sim.energy() - e0, 1e-15);
}

// A robot dropped onto its main body: the model's illegal contact is reported.
TEST_F(SimRobotTest, ReportsIllegalContact) {
  sim::Configuration q = sim::StandingPose(sim.params(), 0.2, -0.4);
  q.y = 0.01;
  q.pitch = 1.4;
  sim.Reset(sim::RobotState::WithMotorsAtJoints(q, sim::Configuration{}));
  SimRobot robot(&sim);
  ASSERT_TRUE(robot.Init().ok());
  ASSERT_TRUE(robot.Enable().ok());
  ASSERT_TRUE(robot.Write({}).ok());
  Sensors s;
  ASSERT_TRUE(robot.Read(&s).ok());
  EXPECT_TRUE(s.illegal_contact);
  EXPECT_EQ(robot.last_report().illegal_body, sim::Body::kMainBody);
}

}  // namespace
}  // namespace ramone::control

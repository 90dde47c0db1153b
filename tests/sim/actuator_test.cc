#include "sim/actuator.h"

#include <gtest/gtest.h>

#include <cmath>

namespace ramone::sim {
namespace {

// One SEA with its joint held fixed (alpha = 0): the motor side is a mass-spring with period
// 2 pi sqrt(J / k). Measured from the zero crossings of the hand-integrated motor angle.
double MeasuredPeriod(const ActuatorParams& a, double h) {
  double phi = 0.1;
  double phi_dot = 0.0;
  double last_crossing = -1.0;
  double first_crossing = -1.0;
  int crossings = 0;
  for (int k = 0; k < 200000; ++k) {
    const double before = phi;
    StepMotor(a, 0.0, SpringTorque(a, phi, phi_dot, 0.0, 0.0), h, &phi, &phi_dot);
    if (before > 0.0 && phi <= 0.0) {  // downward crossing, interpolated
      const double t = (k + before / (before - phi)) * h;
      if (first_crossing < 0.0) first_crossing = t;
      last_crossing = t;
      ++crossings;
      if (crossings == 11) break;
    }
  }
  return (last_crossing - first_crossing) / (crossings - 1);
}

TEST(ActuatorTest, FixedJointOscillationPeriodIsTwoPiSqrtJOverK) {
  const ModelParams p;
  for (ActuatorParams a : {p.hip, p.knee}) {
    a.spring_damping = 0.0;
    const double expected = 2.0 * M_PI * std::sqrt(a.motor_inertia / a.spring_stiffness);
    const double measured = MeasuredPeriod(a, p.time_step);
    EXPECT_NEAR(measured / expected, 1.0, 0.01) << "k = " << a.spring_stiffness;
  }
}

TEST(ActuatorTest, SpringTorqueIsStiffnessTimesDeflectionPlusDamping) {
  const ActuatorParams a = ModelParams{}.hip;
  EXPECT_DOUBLE_EQ(SpringTorque(a, 0.3, 1.0, 0.1, 0.5), 70.0 * 0.2 + 7.0 * 0.5);
}

TEST(ActuatorTest, TorqueIsClippedAtTheAbsoluteLimit) {
  const ActuatorParams a = ModelParams{}.hip;
  bool limited = false;
  EXPECT_DOUBLE_EQ(LimitTorque(a, 35.0, 0.0, &limited), 20.0);
  EXPECT_TRUE(limited);
  EXPECT_DOUBLE_EQ(LimitTorque(a, -35.0, 0.0, &limited), -20.0);
  EXPECT_DOUBLE_EQ(LimitTorque(a, 12.0, 0.0, &limited), 12.0);
  EXPECT_FALSE(limited);
}

TEST(ActuatorTest, TorqueSpeedLineLimitsNearNoLoadSpeed) {
  const ActuatorParams a = ModelParams{}.hip;
  const double stall = 1860.0 / 7.84;
  // At 95 % of the no-load speed only 5 % of the stall torque is left in the driving direction,
  const double speed = 0.95 * a.no_load_speed;
  EXPECT_NEAR(LimitTorque(a, 20.0, speed), 0.05 * stall, 1e-9);
  // while braking is limited only by the absolute limit, in both directions of motion.
  EXPECT_DOUBLE_EQ(LimitTorque(a, -20.0, speed), -20.0);
  EXPECT_DOUBLE_EQ(LimitTorque(a, 20.0, -speed), 20.0);
  EXPECT_NEAR(LimitTorque(a, -20.0, -speed), -0.05 * stall, 1e-9);
  // Above the no-load speed the motor can only brake.
  EXPECT_DOUBLE_EQ(LimitTorque(a, 5.0, 1.5 * a.no_load_speed), -20.0);
  EXPECT_DOUBLE_EQ(LimitTorque(a, -5.0, -1.5 * a.no_load_speed), 20.0);
  EXPECT_LT(LimitTorque(a, 0.0, 1.01 * a.no_load_speed), 0.0);
}

}  // namespace
}  // namespace ramone::sim

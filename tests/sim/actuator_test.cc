#include "sim/actuator.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace ramone::sim {
namespace {

// One SEA with its joint held fixed (alpha = 0) and a constant motor torque u: the motor side
// is a mass-spring about the deflection where the spring torque equals u. Period from the
// crossings of the hand-integrated motor angle through its mean, m0.
double MeasuredPeriod(double phi0, double u, double m0, double h, auto&& torque,
                      const ActuatorParams& a) {
  double phi = phi0;
  double phi_dot = 0.0;
  double last_crossing = -1.0;
  double first_crossing = -1.0;
  int crossings = 0;
  for (int k = 0; k < 200000; ++k) {
    const double before = phi;
    StepMotor(a, u, torque(phi, phi_dot), h, &phi, &phi_dot);
    if (before > m0 && phi <= m0) {  // downward crossing, interpolated
      const double t = (k + (before - m0) / (before - phi)) * h;
      if (first_crossing < 0.0) first_crossing = t;
      last_crossing = t;
      ++crossings;
      if (crossings == 11) break;
    }
  }
  return (last_crossing - first_crossing) / (crossings - 1);
}

TEST(ActuatorTest, HipOnAFixedJointRingsAtTwoPiSqrtJOverK) {
  const ModelParams p;
  ActuatorParams a = p.hip;
  a.spring_damping = 0.0;
  const double expected = 2.0 * M_PI * std::sqrt(a.motor_inertia / a.spring_stiffness);
  const double measured = MeasuredPeriod(
      0.1, 0.0, 0.0, p.time_step,
      [&](double phi, double phi_dot) { return SpringTorque(a, phi, phi_dot, 0.0, 0.0); }, a);
  EXPECT_NEAR(measured / expected, 1.0, 0.01);
}

TEST(ActuatorTest, KneeRingsWithK1BelowAndK2AboveTheSmallDeflection) {
  // Undamped knee, joint fixed at 0 (d = -phi). Held by a constant torque at d = -0.1 (all of
  // the swing 10 sigma below the small deflection) it rings with k1; at d = 0.2 (10 sigma
  // above) with k2.
  const ModelParams p;
  ActuatorParams a = p.knee;
  KneeSpring s = p.knee_spring;
  a.spring_damping = 0.0;
  s.damping_small = 0.0;
  auto torque = [&](double phi, double phi_dot) {
    return KneeSpringTorque(a, s, phi, phi_dot, 0.0, 0.0);
  };
  struct Case {
    double d_mean;
    double k;
  };
  for (const Case c : {Case{-0.1, s.stiffness_small}, Case{0.2, a.spring_stiffness}}) {
    const double m0 = -c.d_mean;
    const double u = torque(m0, 0.0);
    const double expected = 2.0 * M_PI * std::sqrt(a.motor_inertia / c.k);
    const double measured = MeasuredPeriod(m0 + 0.04, u, m0, p.time_step, torque, a);
    EXPECT_NEAR(measured / expected, 1.0, 0.01) << "d = " << c.d_mean;
  }
}

TEST(ActuatorTest, SpringTorqueIsStiffnessTimesDeflectionPlusDamping) {
  const ActuatorParams a = ModelParams{}.hip;
  EXPECT_DOUBLE_EQ(SpringTorque(a, 0.3, 1.0, 0.1, 0.5), 70.0 * 0.2 + 7.0 * 0.5);
}

TEST(ActuatorTest, SoftplusAndLogisticAreTheSmoothMaxAndStep) {
  EXPECT_NEAR(Softplus(0.0, 0.01), 0.01 * std::log(2.0), 1e-15);
  EXPECT_NEAR(Softplus(0.3, 0.01), 0.3, 1e-14);
  EXPECT_NEAR(Softplus(-0.3, 0.01), 0.0, 1e-14);
  EXPECT_NEAR(Softplus(1e3, 0.01), 1e3, 1e-9);  // no overflow
  EXPECT_DOUBLE_EQ(Logistic(0.0, 0.01), 0.5);
  EXPECT_NEAR(Logistic(0.2, 0.01), 1.0, 1e-8);
  EXPECT_NEAR(Logistic(-0.2, 0.01), 0.0, 1e-8);
  EXPECT_NEAR(Logistic(0.01, 0.01) + Logistic(-0.01, 0.01), 1.0, 1e-15);
}

TEST(ActuatorTest, KneeSpringHasTheSourcesStiffnessesAndIsContinuous) {
  const ModelParams p;
  const ActuatorParams& a = p.knee;
  const KneeSpring& s = p.knee_spring;
  auto elastic = [&](double d) { return KneeSpringTorque(a, s, 0.0, 0.0, d, 0.0); };
  // Slopes well below and well above the small deflection.
  const double e = 1e-4;
  // (15 sigma from the switch the logistic tails are 3e-7.)
  EXPECT_NEAR(-(elastic(-0.1 + e) - elastic(-0.1 - e)) / (2 * e), 80.0, 1e-4);
  EXPECT_NEAR(-(elastic(0.3 + e) - elastic(0.3 - e)) / (2 * e), 36.0, 1e-4);
  // Nearly relaxed at zero deflection; a linear spring's value far from the switch.
  EXPECT_LT(std::abs(elastic(0.0)), 0.005);
  EXPECT_NEAR(elastic(0.3), -36.0 * 0.3 - 44.0 * 0.05, 1e-9);
  // Continuous: on a 1e-5 rad grid across the switch no step exceeds the steepest slope.
  double worst = 0.0;
  for (double d = -0.2; d < 0.3; d += 1e-5) {
    worst = std::max(worst, std::abs(elastic(d + 1e-5) - elastic(d)));
  }
  EXPECT_LT(worst, 80.0 * 1e-5 * 1.0001);
  EXPECT_GT(worst, 80.0 * 1e-5 * 0.99);
  // Monotone: a spring, not a well.
  for (double d = -0.2; d < 0.3; d += 1e-3) EXPECT_LT(elastic(d + 1e-3), elastic(d)) << d;
}

TEST(ActuatorTest, KneeSpringEnergyIsContinuousAndItsTorqueIsMinusItsSlope) {
  const ModelParams p;
  const ActuatorParams& a = p.knee;
  const KneeSpring& s = p.knee_spring;
  const double e = 1e-6;
  double last = KneeSpringPotential(a, s, -0.3);
  for (double d = -0.3; d <= 0.4; d += 1e-3) {
    const double slope =
        (KneeSpringPotential(a, s, d + e) - KneeSpringPotential(a, s, d - e)) / (2 * e);
    EXPECT_NEAR(-slope, KneeSpringTorque(a, s, 0.0, 0.0, d, 0.0), 1e-6) << "d = " << d;
    const double v = KneeSpringPotential(a, s, d);
    EXPECT_LT(std::abs(v - last), 80.0 * 0.4 * 1e-3) << "d = " << d;  // no jump
    last = v;
  }
  // Both sides of y = 0 of the softplus integral meet, and a linear spring is k d^2 / 2.
  const double ds = s.small_deflection;
  EXPECT_NEAR(KneeSpringPotential(a, s, ds + 1e-12), KneeSpringPotential(a, s, ds - 1e-12), 1e-10);
  KneeSpring linear = s;
  linear.stiffness_small = a.spring_stiffness;
  EXPECT_NEAR(KneeSpringPotential(a, linear, 0.3), 0.5 * 36.0 * 0.09, 1e-12);
  // Far above the switch: k2 d^2 / 2 + (k1 - k2) (d_s d - d_s^2 / 2 - sigma^2 pi^2 / 6).
  const double d = 0.4;
  const double sig = s.sigma;
  EXPECT_NEAR(KneeSpringPotential(a, s, d),
              0.5 * 36.0 * d * d + 44.0 * (ds * d - 0.5 * ds * ds - sig * sig * M_PI * M_PI / 6.0),
              1e-9);
}

TEST(ActuatorTest, KneeDampingSwitchesBetweenB1AndB2) {
  const ModelParams p;
  const ActuatorParams& a = p.knee;
  const KneeSpring& s = p.knee_spring;
  // Damping torque alone: the elastic part at the same deflection subtracted.
  auto damping = [&](double d, double d_dot) {
    return (KneeSpringTorque(a, s, 0.0, 0.0, d, d_dot) - KneeSpringTorque(a, s, 0.0, 0.0, d, 0.0)) /
           -d_dot;
  };
  EXPECT_NEAR(damping(-0.1, -1.0), 10.0, 1e-5);  // below the switch, deflection shrinking: b1
  EXPECT_NEAR(damping(-0.1, 1.0), 1.0, 1e-5);    // growing: b2
  EXPECT_NEAR(damping(0.3, -1.0), 1.0, 1e-5);    // above the switch: b2 either way
  EXPECT_NEAR(damping(0.3, 1.0), 1.0, 1e-5);
  EXPECT_NEAR(damping(s.small_deflection, -1.0), 5.5, 1e-5);  // halfway at the switch
}

TEST(ActuatorTest, TorqueIsClippedAtTheSourcesBound) {
  const ActuatorParams a = ModelParams{}.hip;
  const double limit = 0.0707 * 1860.0 / 7.84;
  bool limited = false;
  EXPECT_DOUBLE_EQ(LimitTorque(a, 35.0, 0.0, &limited), limit);
  EXPECT_TRUE(limited);
  EXPECT_DOUBLE_EQ(LimitTorque(a, -35.0, 0.0, &limited), -limit);
  EXPECT_DOUBLE_EQ(LimitTorque(a, 12.0, 0.0, &limited), 12.0);
  EXPECT_FALSE(limited);
  // Full torque is available up to the speed bound in both directions.
  const double below = 0.99 * a.speed_limit();
  EXPECT_DOUBLE_EQ(LimitTorque(a, 35.0, below), limit);
  EXPECT_DOUBLE_EQ(LimitTorque(a, -35.0, -below), -limit);
}

TEST(ActuatorTest, PastTheSpeedBoundTheMotorMayOnlyBrake) {
  const ActuatorParams a = ModelParams{}.knee;
  const double limit = a.torque_limit();
  const double past = 1.01 * a.speed_limit();
  ASSERT_LT(past, a.no_load_speed);
  bool limited = false;
  EXPECT_DOUBLE_EQ(LimitTorque(a, 5.0, past, &limited), 0.0);  // driving: nothing
  EXPECT_TRUE(limited);
  EXPECT_DOUBLE_EQ(LimitTorque(a, -5.0, past, &limited), -5.0);  // braking: as commanded
  EXPECT_FALSE(limited);
  EXPECT_DOUBLE_EQ(LimitTorque(a, -50.0, past), -limit);
  EXPECT_DOUBLE_EQ(LimitTorque(a, -5.0, -past), 0.0);
  EXPECT_DOUBLE_EQ(LimitTorque(a, 50.0, -past), limit);
  // Beyond the no-load speed the back EMF brakes even at zero command.
  EXPECT_DOUBLE_EQ(LimitTorque(a, 5.0, 1.5 * a.no_load_speed), -limit);
  EXPECT_DOUBLE_EQ(LimitTorque(a, -5.0, -1.5 * a.no_load_speed), limit);
  EXPECT_LT(LimitTorque(a, 0.0, 1.01 * a.no_load_speed), 0.0);
}

}  // namespace
}  // namespace ramone::sim

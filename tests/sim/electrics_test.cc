#include "sim/electrics.h"

#include <gtest/gtest.h>

#include <cmath>

namespace ramone::sim {
namespace {

TEST(ElectricsTest, CopperLossIsTorqueSquaredTimesOmegaSquaredOverPower) {
  const ModelParams p;
  EXPECT_NEAR(CopperLoss(p.hip, 20.0), 400.0 * 7.84 * 7.84 / 1860.0, 1e-12);
  EXPECT_NEAR(CopperLoss(p.knee, -10.0), 100.0 * 7.01 * 7.01 / 1860.0, 1e-12);
  EXPECT_DOUBLE_EQ(CopperLoss(p.knee, 0.0), 0.0);
}

TEST(ElectricsTest, PowerSumsMechanicalPowerAndCopperLossOfAllMotors) {
  const ModelParams p;
  const ActuatorArray u = {1.0, -2.0, 3.0, -4.0};
  const ActuatorArray w = {0.5, 0.5, -1.0, 2.0};
  double expected = 0.0;
  for (int i = 0; i < kNumActuators; ++i) {
    expected += u[i] * w[i] + CopperLoss(i % 2 == 0 ? p.hip : p.knee, u[i]);
  }
  EXPECT_NEAR(ElectricalPower(p, u, w), expected, 1e-12);
}

// Integrates a prescribed profile with the model's step, speed sampled mid-step.
template <typename Profile>
double Integrate(const ModelParams& p, double duration, Profile profile) {
  EnergyAccount account;
  const int steps = static_cast<int>(std::lround(duration / p.time_step));
  for (int k = 0; k < steps; ++k) {
    ActuatorArray u{};
    ActuatorArray w{};
    profile((k + 0.5) * p.time_step, &u, &w);
    account.Add(ElectricalPower(p, u, w), p.time_step);
  }
  return account.energy();
}

TEST(ElectricsTest, RampThroughZeroPowerMatchesTheAnalyticIntegral) {
  // Constant torque U on the hip motor, speed ramping from -W to W over T: P(t) is linear and
  // crosses zero; only the part above zero is drawn from the supply.
  const ModelParams p;
  const double U = 10.0;
  const double W = 5.0;
  const double T = 2.0;
  const double cu = CopperLoss(p.hip, U);
  const double p0 = -U * W + cu;
  const double p1 = U * W + cu;
  const double t0 = T * (-p0) / (p1 - p0);
  const double analytic = 0.5 * p1 * (T - t0);
  const double e = Integrate(p, T, [&](double t, ActuatorArray* u, ActuatorArray* w) {
    (*u)[0] = U;
    (*w)[0] = -W + 2.0 * W * t / T;
  });
  EXPECT_NEAR(e / analytic, 1.0, 1e-3);
  // And clearly not the signed integral (which regeneration would give).
  EXPECT_GT(e, 1.5 * cu * T);
}

TEST(ElectricsTest, SinusoidalProfilesMatchTheAnalyticIntegral) {
  const ModelParams p;
  const double U = 8.0;
  const double W = 3.0;
  const double omega = 2.0 * M_PI * 1.5;
  const double T = 2.0;  // three full periods
  // In phase on the knee of leg 1: P = (U W + c U^2) sin^2, E = (U W + c U^2) T / 2.
  const double cu = CopperLoss(p.knee, U);
  const double in_phase = Integrate(p, T, [&](double t, ActuatorArray* u, ActuatorArray* w) {
    (*u)[3] = U * std::sin(omega * t);
    (*w)[3] = W * std::sin(omega * t);
  });
  EXPECT_NEAR(in_phase / ((U * W + cu) * T / 2.0), 1.0, 1e-3);
  // In anti-phase the motor only brakes (U W > c U^2): no energy is drawn at all.
  ASSERT_GT(U * W, cu);
  const double anti = Integrate(p, T, [&](double t, ActuatorArray* u, ActuatorArray* w) {
    (*u)[3] = U * std::sin(omega * t);
    (*w)[3] = -W * std::sin(omega * t);
  });
  EXPECT_DOUBLE_EQ(anti, 0.0);
}

TEST(ElectricsTest, AccountResets) {
  EnergyAccount a;
  a.Add(10.0, 0.5);
  a.Add(-100.0, 0.5);
  EXPECT_DOUBLE_EQ(a.energy(), 5.0);
  a.Reset();
  EXPECT_DOUBLE_EQ(a.energy(), 0.0);
}

}  // namespace
}  // namespace ramone::sim

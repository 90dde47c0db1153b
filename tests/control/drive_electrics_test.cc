#include "control/drive_electrics.h"

#include <gtest/gtest.h>

#include "sim/electrics.h"

namespace ramone::control {
namespace {

// Power from currents is the model's u phi_dot plus its copper loss, at any bus voltage.
TEST(DriveElectricsTest, PowerFromCurrentsIsTheModelsElectricalPower) {
  const sim::ModelParams model;
  const sim::ActuatorArray u{12.0, -7.5, 3.25, 19.0};
  const sim::ActuatorArray phi_dot{1.5, -4.0, 0.0, 2.2};
  const double expected = sim::ElectricalPower(model, u, phi_dot);
  for (double v : {24.0, kNominalBusVoltage, 60.0}) {
    const sim::ActuatorArray current = MotorCurrents(model, v, u);
    EXPECT_NEAR(DrivePower(model, v, current, phi_dot), expected, 1e-9 * std::abs(expected));
    for (int i = 0; i < sim::kNumActuators; ++i) {
      EXPECT_NEAR(MotorTorque(ActuatorOf(model, i), v, current[i]), u[i], 1e-12);
    }
  }
}

// The motor's constants at its own supply: stall torque k_t V / R and no-load speed V / k_t
// are the model's tau_0 and omega_0; a stalled motor dissipates I^2 R, the copper loss.
TEST(DriveElectricsTest, ConstantsReproduceStallTorqueNoLoadSpeedAndCopperLoss) {
  const sim::ModelParams model;
  const double v = kNominalBusVoltage;
  for (const sim::ActuatorParams* a : {&model.hip, &model.knee}) {
    const double kt = TorqueConstant(*a, v), r = WindingResistance(*a, v);
    EXPECT_NEAR(kt * v / r, a->stall_torque(), 1e-9);
    EXPECT_NEAR(v / kt, a->no_load_speed, 1e-12);
    const double i = MotorCurrent(*a, v, 10.0);
    EXPECT_NEAR(MotorPower(*a, v, i, 0.0), sim::CopperLoss(*a, 10.0), 1e-9);
    EXPECT_NEAR(i * i * r, sim::CopperLoss(*a, 10.0), 1e-9);
  }
  EXPECT_EQ(&ActuatorOf(model, 0), &model.hip);
  EXPECT_EQ(&ActuatorOf(model, 3), &model.knee);
}

}  // namespace
}  // namespace ramone::control

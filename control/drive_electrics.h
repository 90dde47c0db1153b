#pragma once

#include "sim/model_params.h"
#include "sim/state.h"

namespace ramone::control {

// What the motor drives measure, from the model's motor constants (sim/electrics.h) at a bus
// voltage V. A DC motor with no-load speed omega_0 and power P = V^2 / R at supply V has,
// on the joint side of the gearbox,
//   torque constant   k_t = V / omega_0                 (N m/A; also the back-EMF constant)
//   winding resistance R = V^2 / P                     (Ohm)
//   current           I = u / k_t
//   electrical power  P_m = I (R I + k_t phi_dot) = u phi_dot + u^2 omega_0^2 / P
// the last being the model's u phi_dot plus its copper loss, so that power computed from
// measured currents is the model's P_el. The bus current is I_bus = max(0, sum P_m) / V (the
// supply takes no power back, as in the model's energy account).

// RAMone's nominal bus voltage in this project (not a published figure; only the ratios
// above enter the physics, the voltage only scales the reported currents).
inline constexpr double kNominalBusVoltage = 48.0;

double TorqueConstant(const sim::ActuatorParams& a, double bus_voltage);
double WindingResistance(const sim::ActuatorParams& a, double bus_voltage);
double MotorCurrent(const sim::ActuatorParams& a, double bus_voltage, double torque);
double MotorTorque(const sim::ActuatorParams& a, double bus_voltage, double current);
// P_m of one motor, W, from its current and motor speed.
double MotorPower(const sim::ActuatorParams& a, double bus_voltage, double current, double phi_dot);
// The four motors' currents for torques u.
sim::ActuatorArray MotorCurrents(const sim::ModelParams& model, double bus_voltage,
                                 const sim::ActuatorArray& u);
// sum P_m over the four motors, W (may be negative).
double DrivePower(const sim::ModelParams& model, double bus_voltage,
                  const sim::ActuatorArray& current, const sim::ActuatorArray& phi_dot);

// The actuator parameters of actuator index i (hips even, knees odd).
const sim::ActuatorParams& ActuatorOf(const sim::ModelParams& model, int i);

}  // namespace ramone::control

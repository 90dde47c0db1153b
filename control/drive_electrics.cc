#include "control/drive_electrics.h"

namespace ramone::control {

double TorqueConstant(const sim::ActuatorParams& a, double v) { return v / a.no_load_speed; }

double WindingResistance(const sim::ActuatorParams& a, double v) { return v * v / a.motor_power; }

double MotorCurrent(const sim::ActuatorParams& a, double v, double torque) {
  return torque / TorqueConstant(a, v);
}

double MotorTorque(const sim::ActuatorParams& a, double v, double current) {
  return current * TorqueConstant(a, v);
}

double MotorPower(const sim::ActuatorParams& a, double v, double current, double phi_dot) {
  return current * (WindingResistance(a, v) * current + TorqueConstant(a, v) * phi_dot);
}

const sim::ActuatorParams& ActuatorOf(const sim::ModelParams& model, int i) {
  return i % 2 == sim::kHip ? model.hip : model.knee;
}

sim::ActuatorArray MotorCurrents(const sim::ModelParams& model, double v,
                                 const sim::ActuatorArray& u) {
  sim::ActuatorArray current{};
  for (int i = 0; i < sim::kNumActuators; ++i)
    current[i] = MotorCurrent(ActuatorOf(model, i), v, u[i]);
  return current;
}

double DrivePower(const sim::ModelParams& model, double v, const sim::ActuatorArray& current,
                  const sim::ActuatorArray& phi_dot) {
  double p = 0.0;
  for (int i = 0; i < sim::kNumActuators; ++i) {
    p += MotorPower(ActuatorOf(model, i), v, current[i], phi_dot[i]);
  }
  return p;
}

}  // namespace ramone::control

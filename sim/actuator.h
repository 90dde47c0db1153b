#pragma once

#include "sim/model_params.h"

namespace ramone::sim {

// Series elastic actuator (joint side of the gearbox): motor angle phi, joint angle alpha.
//   spring torque on the joint   tau_s = k (phi - alpha) + b (phi_dot - alpha_dot)
//   motor side                   J phi_ddot = u - tau_s
// The motor side is integrated by hand, semi-implicit Euler with the physics step h:
//   phi_dot += h (u - tau_s) / J;   phi += h phi_dot.

double SpringTorque(const ActuatorParams& a, double phi, double phi_dot, double alpha,
                    double alpha_dot);

// Motor torque limits at motor speed phi_dot (joint side). The linear torque-speed line of
// a voltage-limited DC motor, u in [-tau_0 (1 + phi_dot / omega_0), tau_0 (1 - phi_dot /
// omega_0)], intersected with |u| <= torque_limit. Above the no-load speed the back EMF
// exceeds the supply and only braking is left (when the two ranges do not meet at all, the
// result is the absolute limit against the motion). Returns the clipped command; sets
// *limited (when given) when the command was clipped.
double LimitTorque(const ActuatorParams& a, double u, double phi_dot, bool* limited = nullptr);

// One semi-implicit Euler step of the motor side (see above). h in s.
void StepMotor(const ActuatorParams& a, double u, double tau_s, double h, double* phi,
               double* phi_dot);

}  // namespace ramone::sim

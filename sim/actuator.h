#pragma once

#include "sim/model_params.h"

namespace ramone::sim {

// Series elastic actuator (joint side of the gearbox): motor angle phi, joint angle alpha.
//   hip spring torque on the joint   tau_s = k (phi - alpha) + b (phi_dot - alpha_dot)
//   knee spring torque               KneeSpringTorque below
//   motor side                       J phi_ddot = u - tau_s
// The motor side is integrated by hand, semi-implicit Euler with the physics step h:
//   phi_dot += h (u - tau_s) / J;   phi += h phi_dot.

// sigma ln(1 + e^(x / sigma)), evaluated without overflow; smooth max(0, x). The source
// switches to max(0, x) for |x / sigma| > 10 (a step of 4.5e-5 sigma); this is the exact
// function, so torque and energy are continuous everywhere.
double Softplus(double x, double sigma);
// 1 / (1 + e^(-x / sigma)), a smooth step from 0 to 1 (the source's `Sigmoid`).
double Logistic(double x, double sigma);

// Linear spring and damper (the hip).
double SpringTorque(const ActuatorParams& a, double phi, double phi_dot, double alpha,
                    double alpha_dot);
// Potential energy of the linear spring at deflection d = alpha - phi, J: k d^2 / 2.
double SpringPotential(const ActuatorParams& a, double deflection);

// The knee's nonlinear spring and switching damper (sim/model_params.h, KneeSpring), with
// d = alpha - phi, k2 = a.spring_stiffness, b2 = a.spring_damping:
//   tau_s = k1 (phi - alpha) + (k1 - k2) Softplus(d - d_s, sigma) + b (phi_dot - alpha_dot)
//   b = L(-d_dot) [(b1 - b2) L(d_s - d) + b2] + L(d_dot) b2,   L = Logistic(., sigma).
// Stiffness k1 for d well below d_s, k2 well above; damping b1 while the deflection is below
// d_s and shrinking, b2 otherwise. Each leg's knee uses its own deflection and rate. (The
// source's right knee takes the left knee's b in its series-elastic branch, a copy slip; here
// the law is the same for both legs.)
double KneeSpringTorque(const ActuatorParams& a, const KneeSpring& s, double phi, double phi_dot,
                        double alpha, double alpha_dot);
// Potential energy of the knee spring's elastic part at deflection d, J:
//   V(d) = k1 d^2 / 2 - (k1 - k2) F(d - d_s),   F(x) = integral_-inf^x Softplus(t, sigma) dt,
// so that the elastic torque on the joint is -dV/dd (a linear spring, k1 = k2, gives k d^2 / 2).
double KneeSpringPotential(const ActuatorParams& a, const KneeSpring& s, double deflection);

// Motor torque limits at motor speed phi_dot (joint side). The source's box |u| <= c_lim P /
// omega_0, intersected with the linear torque-speed line of a voltage-limited DC motor,
// u in [-tau_0 (1 + phi_dot / omega_0), tau_0 (1 - phi_dot / omega_0)]. Past the speed bound
// |phi_dot| > omega_0 (1 - c_lim) the motor may only brake (u phi_dot <= 0). Far beyond the
// no-load speed the back EMF exceeds the supply: when the ranges do not meet at all, the result
// is the torque limit against the motion. Returns the clipped command; sets *limited (when
// given) when the command was clipped.
double LimitTorque(const ActuatorParams& a, double u, double phi_dot, bool* limited = nullptr);

// One semi-implicit Euler step of the motor side (see above). h in s.
void StepMotor(const ActuatorParams& a, double u, double tau_s, double h, double* phi,
               double* phi_dot);

}  // namespace ramone::sim

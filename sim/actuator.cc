#include "sim/actuator.h"

#include <algorithm>

namespace ramone::sim {

double SpringTorque(const ActuatorParams& a, double phi, double phi_dot, double alpha,
                    double alpha_dot) {
  return a.spring_stiffness * (phi - alpha) + a.spring_damping * (phi_dot - alpha_dot);
}

double LimitTorque(const ActuatorParams& a, double u, double phi_dot, bool* limited) {
  const double stall = a.stall_torque();
  const double speed_ratio = phi_dot / a.no_load_speed;
  // Torque-speed line, then the absolute torque limit.
  const double hi = std::min(a.torque_limit, stall * (1.0 - speed_ratio));
  const double lo = std::max(-a.torque_limit, -stall * (1.0 + speed_ratio));
  // Far beyond the no-load speed the two ranges do not meet: brake at the absolute limit.
  const double clipped = lo > hi ? (phi_dot > 0.0 ? lo : hi) : std::clamp(u, lo, hi);
  if (limited != nullptr) *limited = clipped != u;
  return clipped;
}

void StepMotor(const ActuatorParams& a, double u, double tau_s, double h, double* phi,
               double* phi_dot) {
  *phi_dot += h * (u - tau_s) / a.motor_inertia;
  *phi += h * *phi_dot;
}

}  // namespace ramone::sim

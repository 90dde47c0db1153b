#include "sim/actuator.h"

#include <algorithm>
#include <cmath>

namespace ramone::sim {
namespace {

// Dilogarithm Li2(z) for z in [-1, 0]: Landen's identity maps z to w = z / (z - 1) in
// [0, 1/2], where the power series converges at least as fast as 2^-k.
double DilogNegative(double z) {
  const double w = z / (z - 1.0);
  double term = w;
  double sum = 0.0;
  for (int k = 1; k < 200 && term > 1e-18; ++k) {
    sum += term / (static_cast<double>(k) * k);
    term *= w;
  }
  const double l = std::log1p(-z);
  return -sum - 0.5 * l * l;
}

// F(x) = integral_-inf^x sigma ln(1 + e^(t / sigma)) dt = -sigma^2 Li2(-e^(x / sigma)); for
// x > 0 through the inversion Li2(-e^y) = -pi^2/6 - y^2/2 - Li2(-e^-y).
double SoftplusIntegral(double x, double sigma) {
  const double y = x / sigma;
  if (y <= 0.0) return -sigma * sigma * DilogNegative(-std::exp(y));
  return sigma * sigma * (M_PI * M_PI / 6.0 + 0.5 * y * y + DilogNegative(-std::exp(-y)));
}

}  // namespace

double Softplus(double x, double sigma) {
  const double y = x / sigma;
  return sigma * (std::max(y, 0.0) + std::log1p(std::exp(-std::abs(y))));
}

double Logistic(double x, double sigma) {
  const double y = x / sigma;
  if (y >= 0.0) return 1.0 / (1.0 + std::exp(-y));
  const double e = std::exp(y);
  return e / (1.0 + e);
}

double SpringTorque(const ActuatorParams& a, double phi, double phi_dot, double alpha,
                    double alpha_dot) {
  return a.spring_stiffness * (phi - alpha) + a.spring_damping * (phi_dot - alpha_dot);
}

double SpringPotential(const ActuatorParams& a, double deflection) {
  return 0.5 * a.spring_stiffness * deflection * deflection;
}

double KneeSpringTorque(const ActuatorParams& a, const KneeSpring& s, double phi, double phi_dot,
                        double alpha, double alpha_dot) {
  const double k1 = s.stiffness_small;
  const double k2 = a.spring_stiffness;
  const double b1 = s.damping_small;
  const double b2 = a.spring_damping;
  const double d = alpha - phi;
  const double d_dot = alpha_dot - phi_dot;
  const double b =
      Logistic(-d_dot, s.sigma) * ((b1 - b2) * Logistic(s.small_deflection - d, s.sigma) + b2) +
      Logistic(d_dot, s.sigma) * b2;
  return -k1 * d + (k1 - k2) * Softplus(d - s.small_deflection, s.sigma) - b * d_dot;
}

double KneeSpringPotential(const ActuatorParams& a, const KneeSpring& s, double deflection) {
  const double k1 = s.stiffness_small;
  const double k2 = a.spring_stiffness;
  return 0.5 * k1 * deflection * deflection -
         (k1 - k2) * SoftplusIntegral(deflection - s.small_deflection, s.sigma);
}

double LimitTorque(const ActuatorParams& a, double u, double phi_dot, bool* limited) {
  const double stall = a.stall_torque();
  const double limit = a.torque_limit();
  const double speed_ratio = phi_dot / a.no_load_speed;
  // Torque-speed line, then the source's torque bound.
  double hi = std::min(limit, stall * (1.0 - speed_ratio));
  double lo = std::max(-limit, -stall * (1.0 + speed_ratio));
  // Past the speed bound: braking only.
  const double speed_limit = a.speed_limit();
  if (phi_dot > speed_limit) hi = std::min(hi, 0.0);
  if (phi_dot < -speed_limit) lo = std::max(lo, 0.0);
  // Far beyond the no-load speed the two ranges do not meet: brake at the torque limit.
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

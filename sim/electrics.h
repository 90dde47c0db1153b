#pragma once

#include "sim/model_params.h"
#include "sim/state.h"

namespace ramone::sim {

// Motor electrics (DESIGN.md): copper loss P_cu = u^2 omega_0^2 / P per motor (from
// P_cu = I^2 R with tau_0 = k_t V / R, omega_0 = V / k_t, P = V^2 / R), electrical power
// of the robot P_el = sum_i (u_i phi_dot_i + P_cu,i). The supply takes no power back:
// the energy is E = integral of max(0, P_el) dt.

double CopperLoss(const ActuatorParams& a, double u);

// P_el in W for the four motors, torques u (N m) at speeds phi_dot (rad/s).
double ElectricalPower(const ModelParams& params, const ActuatorArray& u,
                       const ActuatorArray& phi_dot);

// Accumulates E = sum over steps of max(0, P_el) h. Cost of transport E / (m g d) is
// computed by the caller with its own distance.
class EnergyAccount {
 public:
  void Reset() { energy_ = 0.0; }
  // Adds one step of power (W) held for h (s).
  void Add(double power, double h) { energy_ += (power > 0.0 ? power : 0.0) * h; }
  double energy() const { return energy_; }  // J

 private:
  double energy_ = 0.0;
};

}  // namespace ramone::sim

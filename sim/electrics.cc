#include "sim/electrics.h"

namespace ramone::sim {

double CopperLoss(const ActuatorParams& a, double u) {
  return u * u * a.no_load_speed * a.no_load_speed / a.motor_power;
}

double ElectricalPower(const ModelParams& params, const ActuatorArray& u,
                       const ActuatorArray& phi_dot) {
  double power = 0.0;
  for (int i = 0; i < kNumActuators; ++i) {
    const ActuatorParams& a = (i % 2 == kHip) ? params.hip : params.knee;
    power += u[i] * phi_dot[i] + CopperLoss(a, u[i]);
  }
  return power;
}

}  // namespace ramone::sim

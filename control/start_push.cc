#include "control/start_push.h"

#include <algorithm>
#include <limits>

namespace ramone::control {

double StartPush::Deficit(double desired_speed, double start_speed, double orbit_speed) const {
  if (!(desired_speed <= max_speed && orbit_speed > 0.0)) return 0.0;
  return std::clamp(1.0 - start_speed / orbit_speed, 0.0, 0.5);
}

double StartPush::Amplitude(double desired_speed, double start_speed, double orbit_speed) const {
  if (!(gain > 0.0)) return 0.0;
  return gain * Deficit(desired_speed, start_speed, orbit_speed);
}

double StartPush::LeanAmplitude(double desired_speed, double start_speed,
                                double orbit_speed) const {
  if (!(lean > 0.0)) return 0.0;
  return lean * Deficit(desired_speed, start_speed, orbit_speed);
}

StartPush::Amplitudes StartPush::Recovery(double desired_speed, double touchdown_speed,
                                          double orbit_speed) const {
  if (!(recovery > 0.0 && desired_speed <= max_speed && orbit_speed > 0.0)) return {};
  const double e = std::clamp(1.0 - touchdown_speed / orbit_speed, -kMaxRecoverySurplus, 0.5);
  return {.knee = recovery * gain * e, .lean = recovery * lean * e};
}

StartPush WithGaitStartPush(const StartPush& episode, const GaitPush& gait) {
  StartPush p = episode;
  if (gait.gain > 0.0) p.gain = gait.gain;
  if (gait.lean > 0.0) p.lean = gait.lean;
  if (gait.recovery > 0.0) p.recovery = gait.recovery;
  if (gait.gain > 0.0 || gait.lean > 0.0 || gait.recovery > 0.0) {
    p.max_speed = std::numeric_limits<double>::infinity();
  }
  if (gait.phase > 0.0) p.phase = gait.phase;
  return p;
}

}  // namespace ramone::control

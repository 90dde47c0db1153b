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

StartPush WithGaitStartPush(const StartPush& episode, double gait_gain, double gait_phase,
                            double gait_lean) {
  StartPush p = episode;
  if (gait_gain > 0.0) p.gain = gait_gain;
  if (gait_lean > 0.0) p.lean = gait_lean;
  if (gait_gain > 0.0 || gait_lean > 0.0) p.max_speed = std::numeric_limits<double>::infinity();
  if (gait_phase > 0.0) p.phase = gait_phase;
  return p;
}

}  // namespace ramone::control

#include "control/start_push.h"

#include <algorithm>
#include <limits>

namespace ramone::control {

double StartPush::Amplitude(double desired_speed, double start_speed, double orbit_speed) const {
  if (!(gain > 0.0 && desired_speed <= max_speed && orbit_speed > 0.0)) return 0.0;
  return gain * std::clamp(1.0 - start_speed / orbit_speed, 0.0, 0.5);
}

StartPush WithGaitStartPush(const StartPush& episode, double gait_gain, double gait_phase) {
  StartPush p = episode;
  if (gait_gain > 0.0) {
    p.gain = gait_gain;
    p.max_speed = std::numeric_limits<double>::infinity();
  }
  if (gait_phase > 0.0) p.phase = gait_phase;
  return p;
}

}  // namespace ramone::control

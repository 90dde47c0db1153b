#include "control/start_push.h"

#include <algorithm>

namespace ramone::control {

double StartPush::Amplitude(double desired_speed, double start_speed, double orbit_speed) const {
  if (!(gain > 0.0 && desired_speed <= max_speed && orbit_speed > 0.0)) return 0.0;
  return gain * std::clamp(1.0 - start_speed / orbit_speed, 0.0, 0.5);
}

}  // namespace ramone::control

#include "control/start_push.h"

#include <algorithm>
#include <limits>

namespace ramone::control {

namespace {

// The relative speed error 1 - speed / orbit_speed clamped to [lowest, 0.5]; 0 above the push's
// max_speed or for orbit_speed <= 0. The start push's deficit and the step recovery's error.
double RelativeError(const StartPush& p, double desired_speed, double speed, double orbit_speed,
                     double lowest) {
  if (!(desired_speed <= p.max_speed && orbit_speed > 0.0)) return 0.0;
  return std::clamp(1.0 - speed / orbit_speed, lowest, 0.5);
}

}  // namespace

double StartPush::Deficit(double desired_speed, double start_speed, double orbit_speed) const {
  return RelativeError(*this, desired_speed, start_speed, orbit_speed, 0.0);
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
  if (!(recovery > 0.0)) return {};
  const double e =
      RelativeError(*this, desired_speed, touchdown_speed, orbit_speed, -kMaxRecoverySurplus);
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

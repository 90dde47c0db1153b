#pragma once

#include <array>
#include <span>
#include <vector>

#include "proto/gait.pb.h"
#include "sim/model_params.h"

namespace ramone::control {

// Analytic construction of a reference gait from a handful of design parameters
// (pb::GaitDesign). Conventions of sim/state.h; l_t, l_s thigh and shank lengths.
//
// Leg geometry with knee angle b: length l(b) = sqrt(l_t^2 + l_s^2 + 2 l_t l_s cos b), and the
// hip-to-foot line lies e(b) = atan2(l_s sin b, l_t + l_s cos b) from the thigh. A leg whose
// hip-to-foot line is at angle g from the downward vertical (positive: foot ahead) at main
// body pitch th has hip angle  a = g - e(b) - th.
//
// Stance (foot at x = 0): the knee follows a quadratic through (start, mid, end) at
// s = 0, 0.5, 1; the hip is at p(s) = p0 + s L ahead of the foot, g = asin(-p / l), and the
// stance hip holds the pitch: a_st(s) = asin(-p / l(b_st)) - e(b_st) - pitch.
// p0 puts both feet on the ground at the exchange: with a = -p0 behind the front foot and
// L - a ahead of the rear one, a = (L + (l_front^2 - l_rear^2) / L) / 2.
// Swing: the leg angle runs from the stance leg's at s = 1 (trailing foot) to the stance
// leg's at s = 0 (landing foot) along a quartic Bezier [g_a, g_a, g_a + (1/2 + shape)(g_b -
// g_a), g_b + retraction, g_b]; the knee blends linearly from b_st(1) to b_st(0) and flexes
// by lift * s^m (1-s)^n / max (m = 4 peak, n = 4 (1 - peak)).
// The four joint angle curves are sampled and fitted by least squares with degree-6 Beziers
// whose end points are exact, so the legs' references join continuously at the exchange.
//
// The initial state: joint angles at s = 0, motors at the joints, hip speed initial_speed
// along the circle about the stance foot, joint rates B'(0) * initial_speed / L.
// The design's start_push and start_push_phase are copied into the gait as they are (they shape
// no curve, and are not among the ten values a gait design job searches).
//
// Throws std::invalid_argument naming the field when the design is out of range (step
// length <= 0 or unreachable, peak outside (0, 1), non-finite values, speed <= 0).
pb::Gait DesignGait(const sim::ModelParams& model, const pb::GaitDesign& design, double speed);

// A starting design for a speed (where a gait design job starts by default).
pb::GaitDesign DefaultDesign(double speed);

// The searched box of the ten design parameters at speed v, in pb::GaitDesign's field order
// (pitch, stance_knee_start, _mid, _end, swing_knee_lift, swing_knee_peak, swing_leg_shape,
// swing_leg_retraction, step_length, initial_speed). The step length spans 0.5 ... 1.7 times
// DefaultDesign(v)'s and the initial speed 0.4 v ... 1.8 v, so a design carried to another speed
// keeps its unit coordinates when its step length and speed scale with the default's.
constexpr int kDesignDim = 10;
struct DesignBox {
  std::array<double, kDesignDim> lower, upper;
};
DesignBox DesignBoxFor(double speed);

// A design's values in field order, and back.
std::array<double, kDesignDim> DesignValues(const pb::GaitDesign& design);
pb::GaitDesign DesignFromValues(std::span<const double, kDesignDim> values);

// Unit coordinates u = (value - lower) / (upper - lower) of DesignBoxFor(speed), not clamped;
// DesignFromUnit is the inverse (throws std::invalid_argument unless u has kDesignDim entries).
std::vector<double> DesignToUnit(const pb::GaitDesign& design, double speed);
pb::GaitDesign DesignFromUnit(std::span<const double> unit, double speed);

}  // namespace ramone::control

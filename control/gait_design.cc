#include "control/gait_design.h"

#include <Eigen/Dense>
#include <cmath>
#include <functional>
#include <stdexcept>
#include <string>

#include "control/bezier.h"

namespace ramone::control {
namespace {

constexpr int kDegree = 6;
constexpr int kSamples = 61;

struct Leg {
  double lt, ls;
  double Length(double b) const {
    return std::sqrt(lt * lt + ls * ls + 2.0 * lt * ls * std::cos(b));
  }
  double Offset(double b) const { return std::atan2(ls * std::sin(b), lt + ls * std::cos(b)); }
};

double Binomial(int n, int k) {
  double r = 1.0;
  for (int i = 1; i <= k; ++i) r = r * (n - k + i) / i;
  return r;
}

// Least-squares Bezier of kDegree through f(0) and f(1) exactly.
pb::BezierCurve Fit(const std::function<double(double)>& f) {
  const double c0 = f(0.0), cn = f(1.0);
  Eigen::MatrixXd a(kSamples, kDegree - 1);
  Eigen::VectorXd y(kSamples);
  for (int i = 0; i < kSamples; ++i) {
    const double s = static_cast<double>(i) / (kSamples - 1);
    auto basis = [&](int k) {
      return Binomial(kDegree, k) * std::pow(s, k) * std::pow(1.0 - s, kDegree - k);
    };
    for (int k = 1; k < kDegree; ++k) a(i, k - 1) = basis(k);
    y(i) = f(s) - c0 * basis(0) - cn * basis(kDegree);
  }
  const Eigen::VectorXd inner = a.colPivHouseholderQr().solve(y);
  pb::BezierCurve c;
  c.add_control_points(c0);
  for (int k = 0; k < kDegree - 1; ++k) c.add_control_points(inner(k));
  c.add_control_points(cn);
  return c;
}

void Check(bool ok, const char* field) {
  if (!ok) throw std::invalid_argument(std::string("GaitDesign.") + field + " is out of range");
}

// The speed and the design's values but the step length (checked with the leg's geometry): finite,
// and the speed, pitch, knees and swing knee peak in their ranges. Throws naming the field.
void CheckInputs(const pb::GaitDesign& d, double speed) {
  Check(std::isfinite(speed) && speed > 0.0, "speed");
  Check(std::isfinite(d.pitch()) && std::abs(d.pitch()) < 1.0, "pitch");
  Check(std::isfinite(d.stance_knee_start()) && d.stance_knee_start() < 0.0, "stance_knee_start");
  Check(std::isfinite(d.stance_knee_mid()) && d.stance_knee_mid() < 0.0, "stance_knee_mid");
  Check(std::isfinite(d.stance_knee_end()) && d.stance_knee_end() < 0.0, "stance_knee_end");
  Check(std::isfinite(d.swing_knee_lift()), "swing_knee_lift");
  Check(std::isfinite(d.swing_knee_peak()) && d.swing_knee_peak() > 0.05 &&
            d.swing_knee_peak() < 0.95,
        "swing_knee_peak");
  Check(std::isfinite(d.swing_leg_shape()), "swing_leg_shape");
  Check(std::isfinite(d.swing_leg_retraction()), "swing_leg_retraction");
  Check(std::isfinite(d.initial_speed()), "initial_speed");
}

// A leg's state at s = 0 of its joints' curves, moving at s_dot, with the motors at the joints.
void StartLeg(const pb::BezierCurve& hip, const pb::BezierCurve& knee, double s_dot,
              pb::LegState* l) {
  const Bezier bh(
      {hip.control_points().data(), static_cast<std::size_t>(hip.control_points_size())});
  const Bezier bk(
      {knee.control_points().data(), static_cast<std::size_t>(knee.control_points_size())});
  l->set_hip(bh.Value(0.0));
  l->set_knee(bk.Value(0.0));
  l->set_hip_rate(bh.Derivative(0.0) * s_dot);
  l->set_knee_rate(bk.Derivative(0.0) * s_dot);
  l->set_hip_motor(l->hip());
  l->set_knee_motor(l->knee());
  l->set_hip_motor_rate(l->hip_rate());
  l->set_knee_motor_rate(l->knee_rate());
}

// The gait's initial state at s = 0 from its fitted curves: the hip moves on the circle about the
// stance foot (gb: the stance leg's angle at s = 0, p0: the hip's offset from the foot).
void SetInitialState(const pb::GaitDesign& d, const Leg& leg, double gb, double p0, pb::Gait* g) {
  const double v = d.initial_speed();
  const double h = leg.Length(d.stance_knee_start()) * std::cos(gb);
  const double s_dot = v / d.step_length();
  pb::GaitInitialState* init = g->mutable_initial();
  init->set_pitch(d.pitch());
  init->set_body_vx(v);
  init->set_body_vy(-v * p0 / h);
  init->set_pitch_rate(0.0);
  StartLeg(g->stance_hip(), g->stance_knee(), s_dot, init->mutable_stance());
  StartLeg(g->swing_hip(), g->swing_knee(), s_dot, init->mutable_swing());
}

}  // namespace

pb::GaitDesign DefaultDesign(double speed) {
  pb::GaitDesign d;
  d.set_pitch(-0.14);
  d.set_stance_knee_start(-0.55);
  d.set_stance_knee_mid(-0.5);
  d.set_stance_knee_end(-0.4);
  d.set_swing_knee_lift(0.6);
  d.set_swing_knee_peak(0.55);
  d.set_swing_leg_shape(0.0);
  d.set_swing_leg_retraction(0.05);
  d.set_step_length(std::min(0.08 + 0.25 * speed, 0.8 * speed + 0.01));
  d.set_initial_speed(speed);
  return d;
}

DesignBox DesignBoxFor(double v) {
  const double l0 = DefaultDesign(v).step_length();
  return {{-0.35, -1.1, -1.1, -1.1, 0.0, 0.3, -0.3, -0.15, 0.5 * l0, 0.4 * v},
          {0.05, -0.1, -0.1, -0.1, 1.2, 0.8, 0.3, 0.35, 1.7 * l0, 1.8 * v}};
}

std::array<double, kDesignDim> DesignValues(const pb::GaitDesign& d) {
  return {d.pitch(),           d.stance_knee_start(), d.stance_knee_mid(), d.stance_knee_end(),
          d.swing_knee_lift(), d.swing_knee_peak(),   d.swing_leg_shape(), d.swing_leg_retraction(),
          d.step_length(),     d.initial_speed()};
}

pb::GaitDesign DesignFromValues(std::span<const double, kDesignDim> a) {
  pb::GaitDesign d;
  d.set_pitch(a[0]);
  d.set_stance_knee_start(a[1]);
  d.set_stance_knee_mid(a[2]);
  d.set_stance_knee_end(a[3]);
  d.set_swing_knee_lift(a[4]);
  d.set_swing_knee_peak(a[5]);
  d.set_swing_leg_shape(a[6]);
  d.set_swing_leg_retraction(a[7]);
  d.set_step_length(a[8]);
  d.set_initial_speed(a[9]);
  return d;
}

std::vector<double> DesignToUnit(const pb::GaitDesign& design, double speed) {
  const DesignBox box = DesignBoxFor(speed);
  const auto a = DesignValues(design);
  std::vector<double> u(kDesignDim);
  for (int i = 0; i < kDesignDim; ++i) u[i] = (a[i] - box.lower[i]) / (box.upper[i] - box.lower[i]);
  return u;
}

pb::GaitDesign DesignFromUnit(std::span<const double> unit, double speed) {
  if (unit.size() != static_cast<std::size_t>(kDesignDim)) {
    throw std::invalid_argument("a gait design has " + std::to_string(kDesignDim) +
                                " parameters, got " + std::to_string(unit.size()));
  }
  const DesignBox box = DesignBoxFor(speed);
  std::array<double, kDesignDim> a{};
  for (int i = 0; i < kDesignDim; ++i) {
    a[i] = box.lower[i] + unit[i] * (box.upper[i] - box.lower[i]);
  }
  return DesignFromValues(a);
}

pb::Gait DesignGait(const sim::ModelParams& model, const pb::GaitDesign& d, double speed) {
  CheckInputs(d, speed);
  const double L = d.step_length();
  Check(std::isfinite(L) && L > 0.0, "step_length");

  const Leg leg{model.thigh_length, model.shank_length};
  const double th = d.pitch();
  const double k0 = d.stance_knee_start(), k1 = d.stance_knee_end();
  const double kq = 2.0 * d.stance_knee_mid() - 0.5 * (k0 + k1);  // quadratic through the mid
  auto stance_knee = [&](double s) {
    return (1 - s) * (1 - s) * k0 + 2 * s * (1 - s) * kq + s * s * k1;
  };
  const double l_front = leg.Length(k0), l_rear = leg.Length(k1);
  const double a = 0.5 * (L + (l_front * l_front - l_rear * l_rear) / L);
  const double p0 = -a;
  Check(a < 0.95 * l_front && L - a < 0.95 * l_rear && a > -0.5 * L, "step_length");

  auto stance_angle = [&](double s) {  // hip-to-foot line of the stance leg
    const double p = p0 + s * L;
    return std::asin(std::clamp(-p / leg.Length(stance_knee(s)), -1.0, 1.0));
  };
  auto stance_hip = [&](double s) { return stance_angle(s) - leg.Offset(stance_knee(s)) - th; };

  const double ga = stance_angle(1.0), gb = stance_angle(0.0);
  const Bezier swing_angle(std::array<double, 5>{
      ga, ga, ga + (0.5 + d.swing_leg_shape()) * (gb - ga), gb + d.swing_leg_retraction(), gb});
  const double m = 4.0 * d.swing_knee_peak(), n = 4.0 * (1.0 - d.swing_knee_peak());
  const double bump_max = std::pow(d.swing_knee_peak(), m) * std::pow(1.0 - d.swing_knee_peak(), n);
  auto swing_knee = [&](double s) {
    const double base = (1 - s) * k1 + s * k0;
    return base - d.swing_knee_lift() * std::pow(s, m) * std::pow(1.0 - s, n) / bump_max;
  };
  auto swing_hip = [&](double s) { return swing_angle.Value(s) - leg.Offset(swing_knee(s)) - th; };

  pb::Gait g;
  g.set_speed(speed);
  g.set_step_length(L);
  g.set_hip_offset_start(p0);
  g.set_pitch(th);
  *g.mutable_stance_hip() = Fit(stance_hip);
  *g.mutable_stance_knee() = Fit(stance_knee);
  *g.mutable_swing_hip() = Fit(swing_hip);
  *g.mutable_swing_knee() = Fit(swing_knee);
  *g.mutable_design() = d;
  g.set_start_push(d.start_push());
  g.set_start_push_phase(d.start_push_phase());
  g.set_start_lean(d.start_lean());
  g.set_step_recovery(d.step_recovery());

  SetInitialState(d, leg, gb, p0, &g);
  return g;
}

}  // namespace ramone::control

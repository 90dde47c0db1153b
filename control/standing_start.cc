#include "control/standing_start.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "sim/kinematics.h"

namespace ramone::control {
namespace {

// Joint angles putting both feet at `feet` with the hip at (x, y, pitch).
bool PoseFor(const sim::ModelParams& model, double x, double y, double pitch,
             const std::array<sim::Vec2, sim::kNumLegs>& feet, sim::Configuration* q) {
  q->x = x;
  q->y = y;
  q->pitch = pitch;
  for (int leg = 0; leg < sim::kNumLegs; ++leg) {
    double hip = 0.0, knee = 0.0;
    if (!sim::LegAnglesForFoot(model, *q, feet[leg], &hip, &knee)) return false;
    q->joint[sim::ActuatorIndex(leg, sim::kHip)] = hip;
    q->joint[sim::ActuatorIndex(leg, sim::kKnee)] = knee;
  }
  return true;
}

}  // namespace

StandingStartPlan PlanStandingStart(const sim::ModelParams& model, const Gait& gait,
                                    const StandingStartParams& params) {
  const sim::RobotState q0 = InitialRobotState(model, gait, 0);
  const auto feet0 = sim::FootCentres(model, q0.q);
  StandingStartPlan plan;
  plan.params = params;
  plan.feet[0] = {feet0[0].x, model.foot_radius};
  plan.feet[1] = {feet0[1].x, model.foot_radius};
  plan.x_switch = q0.q.x;
  plan.speed = q0.q_dot.x;
  plan.hip_offset_switch = q0.q.x - feet0[0].x;
  if (!(plan.speed > 0.0)) throw std::invalid_argument("standing start: gait speed <= 0");
  const double behind = plan.x_switch - plan.feet[1].x;
  if (!(behind > 0.0)) throw std::invalid_argument("standing start: rear foot not behind hip");
  const double x_s = plan.x_switch - params.push_fraction * behind;
  // Hip height: the orbit's, lowered where a leg would have to straighten beyond a knee of
  // params.min_knee_bend to reach its foot anywhere on the push.
  const double k = -params.min_knee_bend;
  const double reach = std::hypot(model.shank_length * std::sin(k),
                                  model.thigh_length + model.shank_length * std::cos(k));
  double y = q0.q.y;
  for (double x : {x_s, plan.x_switch}) {
    for (const sim::Vec2& f : plan.feet) {
      const double dx = x - f.x;
      if (std::abs(dx) >= reach) throw std::invalid_argument("standing start: foot out of reach");
      y = std::min(y, f.y + std::sqrt(reach * reach - dx * dx));
    }
  }
  if (!PoseFor(model, x_s, y, q0.q.pitch, plan.feet, &plan.pose)) {
    throw std::invalid_argument("standing start: standing pose out of reach");
  }
  sim::Configuration end;
  if (!PoseFor(model, plan.x_switch, y, q0.q.pitch, plan.feet, &end)) {
    throw std::invalid_argument("standing start: hand-over pose out of reach");
  }
  const double distance = plan.x_switch - x_s;
  plan.accel = plan.speed * plan.speed / (2.0 * distance);
  plan.push_time = plan.speed / plan.accel;
  return plan;
}

sim::RobotState StandingStartState(const StandingStartPlan& plan) {
  return sim::RobotState::WithMotorsAtJoints(plan.pose, sim::Configuration{});
}

StartupController::StartupController(const sim::ModelParams& model, const StandingStartPlan& plan,
                                     const Gains& gains, const ControllerParams& params)
    : model_(model), plan_(plan), gains_(gains) {
  d_hip_ =
      2.0 * params.damping_ratio * std::sqrt(std::max(gains_.k_hip, 0.0) * model.hip.motor_inertia);
  d_knee_ = 2.0 * params.damping_ratio *
            std::sqrt(std::max(gains_.k_knee, 0.0) * model.knee.motor_inertia);
}

double StartupController::HipX(double t) const {
  const double tau = std::clamp(t - plan_.params.settle_s, 0.0, plan_.push_time);
  return plan_.pose.x + 0.5 * plan_.accel * tau * tau;
}

sim::ActuatorArray StartupController::Reference(double t) const {
  sim::Configuration q;
  if (!PoseFor(model_, HipX(t), plan_.pose.y, plan_.pose.pitch, plan_.feet, &q)) {
    return plan_.pose.joint;  // cannot happen between two reachable poses of one line
  }
  return q.joint;
}

bool StartupController::Update(const Sensors& s, double t, sim::ActuatorArray* u) {
  const double p = s.q.x - s.foot[0].x;
  if (p >= plan_.hip_offset_switch ||
      t >= plan_.params.settle_s + plan_.push_time + plan_.params.handover_timeout_s) {
    return true;
  }
  constexpr double kDt = 1e-4;
  const sim::ActuatorArray r = Reference(t);
  const sim::ActuatorArray r_plus = Reference(t + kDt), r_minus = Reference(t - kDt);
  for (int i = 0; i < sim::kNumActuators; ++i) {
    const bool hip = i % 2 == sim::kHip;
    const double k = hip ? gains_.k_hip : gains_.k_knee;
    const double d = hip ? d_hip_ : d_knee_;
    const double r_dot = (r_plus[i] - r_minus[i]) / (2.0 * kDt);
    (*u)[i] = k * (r[i] - s.motor[i]) + d * (r_dot - s.motor_rate[i]);
  }
  return false;
}

}  // namespace ramone::control

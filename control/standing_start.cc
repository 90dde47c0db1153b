#include "control/standing_start.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "sim/actuator.h"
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

// Potential of one leg's thigh and shank under gravity and the inertial force of the
// acceleration accel_x (the main body fixed).
double LegPotential(const sim::ModelParams& model, const sim::Configuration& q, int leg,
                    double accel_x) {
  const auto bodies = sim::BodyStates(model, q, sim::Configuration{});
  const sim::Vec2 t = bodies[sim::ThighIndex(leg)].position;
  const sim::Vec2 s = bodies[sim::ShankIndex(leg)].position;
  return model.gravity * (model.thigh_mass * t.y + model.shank_mass * s.y) +
         accel_x * (model.thigh_mass * t.x + model.shank_mass * s.x);
}

void CheckParams(const StandingStartParams& p) {
  if (!(p.handover_phase >= 0.0 && p.handover_phase < 0.9) || !(p.push_distance > 0.0) ||
      !(p.rear_offset >= 0.0) || !(p.handover_speed > 0.0) || !(p.settle_s >= 0.0) ||
      !(p.max_direct_speed > 0.0) || !(p.ramp_step > 0.0)) {
    throw std::invalid_argument("standing start: parameters out of range");
  }
}

// A plan's hand-over from the gait: its phase s_h, the hip offset p_h from the lead foot that the
// lead leg's stance references give there, the first step's p_td, v_h. Returns the hand-over
// pose's hip height above a foot on the ground (before lowering for reach).
double PlanHandover(const sim::ModelParams& model, const Gait& gait, const StandingStartParams& p,
                    StandingStartPlan* plan) {
  plan->params = p;
  plan->phase_switch = p.handover_phase;
  sim::Configuration h;
  h.pitch = gait.pitch;
  h.joint[sim::ActuatorIndex(0, sim::kHip)] = gait.stance_hip.Value(p.handover_phase);
  h.joint[sim::ActuatorIndex(0, sim::kKnee)] = gait.stance_knee.Value(p.handover_phase);
  const sim::Vec2 f0 = sim::LegGeometry(model, h, 0).foot;  // hip at the origin
  plan->hip_offset_switch = -f0.x;
  plan->speed = p.handover_speed * gait.speed;
  if (!(plan->speed > 0.0)) throw std::invalid_argument("standing start: gait speed <= 0");
  // The first step's p_td: phase s_h at p_h, 1 at the gait's p_end.
  const double p_end = gait.hip_offset_end();
  plan->p_td = (plan->hip_offset_switch - p.handover_phase * p_end) / (1.0 - p.handover_phase);
  return model.foot_radius - f0.y;
}

// The plan's poses and push, its feet, x_switch and hand-over set: the hip from x_s to x_switch
// (`distance` = x_switch - x_s as the caller has it) at height y, lowered where a leg would have
// to straighten beyond a knee of min_knee_bend to reach its foot anywhere on the push. Returns
// why it cannot be planned, or nullptr.
const char* PlanPush(const sim::ModelParams& model, const Gait& gait, double x_s, double distance,
                     double y, StandingStartPlan* plan) {
  const StandingStartParams& p = plan->params;
  const double k = -p.min_knee_bend;
  const double reach = std::hypot(model.shank_length * std::sin(k),
                                  model.thigh_length + model.shank_length * std::cos(k));
  for (double x : {x_s, plan->x_switch}) {
    for (const sim::Vec2& f : plan->feet) {
      const double dx = x - f.x;
      if (std::abs(dx) >= reach) return "standing start: foot out of reach";
      y = std::min(y, f.y + std::sqrt(reach * reach - dx * dx));
    }
  }
  if (!PoseFor(model, x_s, y, gait.pitch, plan->feet, &plan->pose)) {
    return "standing start: standing pose out of reach";
  }
  sim::Configuration end;
  if (!PoseFor(model, plan->x_switch, y, gait.pitch, plan->feet, &end)) {
    return "standing start: hand-over pose out of reach";
  }
  plan->accel = plan->speed * plan->speed / (2.0 * distance);
  plan->push_time = plan->speed / plan->accel;
  return nullptr;
}

}  // namespace

sim::ActuatorArray StaticJointTorques(const sim::ModelParams& model, const sim::Configuration& q,
                                      double accel_x) {
  const auto feet = sim::FootCentres(model, q);
  const sim::Vec2 c = sim::CentreOfMass(model, q);
  const double m = model.total_mass();
  const double fx = m * accel_x, fy = m * model.gravity;
  const sim::Vec2 d0{c.x - feet[0].x, c.y - feet[0].y}, d1{c.x - feet[1].x, c.y - feet[1].y};
  const double det = d0.x * d1.y - d1.x * d0.y;
  double l0 = 0.0, l1 = 0.0;
  if (std::abs(det) > 1e-9) {
    l0 = (fx * d1.y - d1.x * fy) / det;
    l1 = (d0.x * fy - fx * d0.y) / det;
  }
  if (!(l0 >= 0.0) || !(l1 >= 0.0) || std::abs(det) <= 1e-9) {
    // One foot would have to pull: the other carries the weight alone.
    const bool front = !(l1 >= 0.0) || (std::abs(det) <= 1e-9 && std::abs(d0.x) < std::abs(d1.x));
    l0 = front ? fy / d0.y : 0.0;
    l1 = front ? 0.0 : fy / d1.y;
  }
  const std::array<sim::Vec2, sim::kNumLegs> force{sim::Vec2{l0 * d0.x, l0 * d0.y},
                                                   sim::Vec2{l1 * d1.x, l1 * d1.y}};
  sim::ActuatorArray tau{};
  constexpr double kEps = 1e-6;
  for (int leg = 0; leg < sim::kNumLegs; ++leg) {
    for (int joint = 0; joint < 2; ++joint) {
      const int i = sim::ActuatorIndex(leg, joint);
      sim::Configuration plus = q, minus = q;
      plus.joint[i] += kEps;
      minus.joint[i] -= kEps;
      const double dv =
          (LegPotential(model, plus, leg, accel_x) - LegPotential(model, minus, leg, accel_x)) /
          (2.0 * kEps);
      const sim::Vec2 fp = sim::FootCentres(model, plus)[leg];
      const sim::Vec2 fm = sim::FootCentres(model, minus)[leg];
      const double jx = (fp.x - fm.x) / (2.0 * kEps), jy = (fp.y - fm.y) / (2.0 * kEps);
      tau[i] = dv - (jx * force[leg].x + jy * force[leg].y);
    }
  }
  return tau;
}

double SpringDeflectionFor(const sim::ModelParams& model, int joint, double tau) {
  if (joint == sim::kHip) return tau / model.hip.spring_stiffness;
  // The knee's spring torque rises monotonically with phi - alpha (slope >= k2 > 0).
  double lo = -1.0, hi = 1.0;
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (lo + hi);
    const double t = sim::KneeSpringTorque(model.knee, model.knee_spring, mid, 0.0, 0.0, 0.0);
    (t < tau ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double StandingStartSpeed(double desired_speed, const StandingStartParams& params) {
  return std::min(desired_speed, params.max_direct_speed);
}

const Gait& StandingStartGait(const GaitLibrary& library, double desired_speed,
                              const StandingStartParams& params) {
  return library.ForSpeed(StandingStartSpeed(desired_speed, params));
}

double NextRampSpeed(double speed, double desired_speed, const StandingStartParams& params) {
  return std::min(desired_speed, speed + params.ramp_step);
}

StandingStartPlan PlanStandingStart(const sim::ModelParams& model, const Gait& gait,
                                    const StandingStartParams& params) {
  CheckParams(params);
  StandingStartPlan plan;
  const double y = PlanHandover(model, gait, params, &plan);
  // Foot 0 at x = 0.
  plan.x_switch = plan.hip_offset_switch;
  const double x_s = plan.x_switch - params.push_distance;
  plan.feet[0] = {0.0, model.foot_radius};
  plan.feet[1] = {x_s - params.rear_offset, model.foot_radius};
  if (const char* why = PlanPush(model, gait, x_s, params.push_distance, y, &plan)) {
    throw std::invalid_argument(why);
  }
  return plan;
}

std::optional<StandingStartPlan> PlanRestart(const sim::ModelParams& model, const Gait& gait,
                                             int lead_leg, double lead_foot_x, double rear_foot_x,
                                             double hip_x, double time,
                                             const StandingStartParams& params) {
  CheckParams(params);
  if (lead_leg != 0 && lead_leg != 1) throw std::invalid_argument("restart: no such leg");
  StandingStartPlan plan;
  plan.lead_leg = lead_leg;
  plan.start_time = time;
  const double y = PlanHandover(model, gait, params, &plan);
  // No settle: the robot is on both feet and still rolling back; held for the standing start's
  // settle it rolls further and more of its restarts fail (docs/robustness.md, "The restart").
  plan.params.settle_s = 0.0;
  plan.x_switch = lead_foot_x + plan.hip_offset_switch;
  // The hip between the feet and at least kMinRestartPush behind the hand-over.
  if (!(rear_foot_x < hip_x && hip_x < lead_foot_x && plan.x_switch - hip_x >= kMinRestartPush)) {
    return std::nullopt;
  }
  plan.feet[lead_leg] = {lead_foot_x, model.foot_radius};
  plan.feet[1 - lead_leg] = {rear_foot_x, model.foot_radius};
  if (PlanPush(model, gait, hip_x, plan.x_switch - hip_x, y, &plan) != nullptr) {
    return std::nullopt;
  }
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
  const double tau = std::clamp(t - plan_.start_time - plan_.params.settle_s, 0.0, plan_.push_time);
  return plan_.pose.x + 0.5 * plan_.accel * tau * tau;
}

double StartupController::Accel(double t) const {
  const double tau = t - plan_.start_time - plan_.params.settle_s;
  return tau >= 0.0 && tau < plan_.push_time ? plan_.accel : 0.0;
}

sim::ActuatorArray StartupController::Reference(double t) const {
  sim::Configuration q;
  if (!PoseFor(model_, HipX(t), plan_.pose.y, plan_.pose.pitch, plan_.feet, &q)) {
    return plan_.pose.joint;  // cannot happen between two reachable poses of one line
  }
  return q.joint;
}

bool StartupController::Update(const Sensors& s, double t, sim::ActuatorArray* u) {
  const double p = s.q.x - s.foot[plan_.lead_leg].x;
  if (p >= plan_.hip_offset_switch || t >= plan_.start_time + plan_.params.settle_s +
                                               plan_.push_time + plan_.params.handover_timeout_s) {
    return true;
  }
  constexpr double kDt = 1e-4;
  sim::Configuration q;
  if (!PoseFor(model_, HipX(t), plan_.pose.y, plan_.pose.pitch, plan_.feet, &q)) q = plan_.pose;
  const sim::ActuatorArray r = q.joint;
  const sim::ActuatorArray r_plus = Reference(t + kDt), r_minus = Reference(t - kDt);
  sim::ActuatorArray ff{}, delta{};
  if (plan_.params.feed_forward) {
    ff = StaticJointTorques(model_, q, Accel(t));
    for (int i = 0; i < sim::kNumActuators; ++i) {
      delta[i] = SpringDeflectionFor(model_, i % 2, ff[i]);
    }
  }
  for (int i = 0; i < sim::kNumActuators; ++i) {
    const bool hip = i % 2 == sim::kHip;
    const double k = hip ? gains_.k_hip : gains_.k_knee;
    const double d = hip ? d_hip_ : d_knee_;
    const double r_dot = (r_plus[i] - r_minus[i]) / (2.0 * kDt);
    (*u)[i] = ff[i] + k * (r[i] + delta[i] - s.motor[i]) + d * (r_dot - s.motor_rate[i]);
  }
  return false;
}

}  // namespace ramone::control

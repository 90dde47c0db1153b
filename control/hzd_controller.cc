#include "control/hzd_controller.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace ramone::control {

double HzdController::ClearanceBump(double s) {
  s = std::clamp(s, 0.0, 1.0);
  return 6.75 * s * s * (1.0 - s);
}

HzdController::HzdController(const sim::ModelParams& model, const Gait& gait, const Gains& gains,
                             double desired_speed, const ControllerParams& params)
    : gait_(&gait), gains_(gains), desired_speed_(desired_speed), params_(params) {
  d_hip_ = 2.0 * params_.damping_ratio *
           std::sqrt(std::max(gains_.k_hip, 0.0) * model.hip.motor_inertia);
  d_knee_ = 2.0 * params_.damping_ratio *
            std::sqrt(std::max(gains_.k_knee, 0.0) * model.knee.motor_inertia);
}

void HzdController::Reset(const Sensors& sensors, int stance_leg) {
  stance_leg_ = stance_leg;
  p_td_ = sensors.q.x - sensors.foot[stance_leg].x;
  step_start_time_ = sensors.time;
  step_start_x_ = sensors.q.x;
  step_speed_ = desired_speed_;
  first_step_ = true;
  phase_ = 0.0;
  push_ = params_.start_push.Amplitude(desired_speed_, sensors.q_dot.x, gait_->initial.body_vx());
  lean_ =
      params_.start_push.LeanAmplitude(desired_speed_, sensors.q_dot.x, gait_->initial.body_vx());
}

void HzdController::Reset(const Sensors& sensors, int stance_leg, double p_td) {
  Reset(sensors, stance_leg);
  // The lean's deficit is against the orbit's speed at touchdown; a step taken over mid-way (the
  // standing start's hand-over) is past the vault it is for.
  lean_ = 0.0;
  p_td_ = p_td;
  phase_ = (sensors.q.x - sensors.foot[stance_leg].x - p_td_) /
           std::max(gait_->hip_offset_end() - p_td_, params_.min_phase_span * gait_->step_length);
}

void HzdController::SetGaitAtNextTouchdown(const Gait& gait, double desired_speed) {
  next_gait_ = &gait;
  next_speed_ = desired_speed;
}

double HzdController::FootPlacementSpeed(const Sensors& sensors) const {
  const double dt = sensors.time - step_start_time_;
  if (params_.foot_placement == pb::FOOT_PLACEMENT_THIS_STEP &&
      desired_speed_ <= params_.foot_placement_max_speed && !first_step_ &&
      dt >= params_.min_step_time_s) {
    return (sensors.q.x - step_start_x_) / dt;
  }
  return step_speed_;
}

bool HzdController::Update(const Sensors& sensors, sim::ActuatorArray* u) {
  double p_end = gait_->hip_offset_end();
  double min_span = params_.min_phase_span * gait_->step_length;
  const double x = sensors.q.x;

  // Touchdown: the swing foot lands ahead of the stance foot late in the step.
  bool touchdown = false;
  const int swing = 1 - stance_leg_;
  phase_ = (x - sensors.foot[stance_leg_].x - p_td_) / std::max(p_end - p_td_, min_span);
  if (phase_ >= params_.touchdown_phase && sensors.contact[swing] &&
      sensors.foot[swing].x > sensors.foot[stance_leg_].x) {
    const double dt = sensors.time - step_start_time_;
    if (dt > 0.0) step_speed_ = (x - step_start_x_) / dt;
    stance_leg_ = swing;
    first_step_ = false;
    p_td_ = x - sensors.foot[stance_leg_].x;
    step_start_time_ = sensors.time;
    step_start_x_ = x;
    touchdown = true;
    if (next_gait_ != nullptr) {
      // The step that begins walks the next gait.
      gait_ = next_gait_;
      desired_speed_ = next_speed_;
      next_gait_ = nullptr;
      p_end = gait_->hip_offset_end();
      min_span = params_.min_phase_span * gait_->step_length;
    }
    // The step recovery (0 when off): the start push again, on this touchdown's speed.
    const StartPush::Amplitudes a =
        params_.start_push.Recovery(desired_speed_, sensors.q_dot.x, gait_->initial.body_vx());
    push_ = a.knee;
    lean_ = a.lean;
  }

  // Phase and its rate.
  const int st = stance_leg_, sw = 1 - stance_leg_;
  const double span = std::max(p_end - p_td_, min_span);
  phase_ = (x - sensors.foot[st].x - p_td_) / span;
  const double s = phase_;
  const double s_dot = sensors.q_dot.x / span;
  const double inside = (s >= 0.0 && s <= 1.0) ? 1.0 : 0.0;

  // Joint references and their rates.
  const double sc = std::clamp(s, 0.0, 1.0);
  const double bump_rate = 6.75 * (2.0 * sc - 3.0 * sc * sc) * inside;
  const double push_phase = std::max(params_.start_push.phase, 1e-6);
  // Each part of the start push (or of the step recovery) fades linearly from its amplitude to 0
  // by push_phase.
  struct Fade {
    double value = 0.0, rate = 0.0;  // rate: d value / ds
  };
  const auto fade = [&](double amplitude) {
    if (!(amplitude != 0.0 && sc < push_phase)) return Fade{};
    return Fade{amplitude * (1.0 - sc / push_phase), inside > 0.0 ? -amplitude / push_phase : 0.0};
  };
  const Fade push = fade(push_), lean = fade(lean_);
  const double fp = gains_.k_fp * (FootPlacementSpeed(sensors) - desired_speed_);
  // The pitch target is the gait's, leaned forward (negative) by the start push's lean.
  const double pitch_error =
      params_.pitch_feedback * (sensors.q.pitch - (gait_->pitch - lean.value));
  const double pitch_rate = params_.pitch_feedback * (sensors.q_dot.pitch + lean.rate * s_dot);
  sim::ActuatorArray r{}, r_dot{};
  r[sim::ActuatorIndex(st, sim::kHip)] = gait_->stance_hip.Value(s) + pitch_error;
  r[sim::ActuatorIndex(st, sim::kKnee)] = gait_->stance_knee.Value(s);
  r[sim::ActuatorIndex(sw, sim::kHip)] = gait_->swing_hip.Value(s) - pitch_error + fp * sc;
  r[sim::ActuatorIndex(sw, sim::kKnee)] =
      gait_->swing_knee.Value(s) - gains_.k_fc * ClearanceBump(s) + push.value;
  r_dot[sim::ActuatorIndex(st, sim::kHip)] = gait_->stance_hip.Derivative(s) * s_dot + pitch_rate;
  r_dot[sim::ActuatorIndex(st, sim::kKnee)] = gait_->stance_knee.Derivative(s) * s_dot;
  r_dot[sim::ActuatorIndex(sw, sim::kHip)] =
      (gait_->swing_hip.Derivative(s) + fp * inside) * s_dot - pitch_rate;
  r_dot[sim::ActuatorIndex(sw, sim::kKnee)] =
      (gait_->swing_knee.Derivative(s) - gains_.k_fc * bump_rate + push.rate) * s_dot;

  // Motor position loops.
  for (int leg = 0; leg < sim::kNumLegs; ++leg) {
    const int h = sim::ActuatorIndex(leg, sim::kHip), k = sim::ActuatorIndex(leg, sim::kKnee);
    (*u)[h] =
        gains_.k_hip * (r[h] - sensors.motor[h]) + d_hip_ * (r_dot[h] - sensors.motor_rate[h]);
    (*u)[k] =
        gains_.k_knee * (r[k] - sensors.motor[k]) + d_knee_ * (r_dot[k] - sensors.motor_rate[k]);
  }
  return touchdown;
}

}  // namespace ramone::control

#include "control/sim_robot.h"

#include <stdexcept>

namespace ramone::control {

SimRobot::SimRobot(sim::Simulation* sim, int steps_per_period, double bus_voltage)
    : sim_(sim),
      steps_per_period_(steps_per_period),
      period_(steps_per_period * sim->params().time_step),
      bus_voltage_(bus_voltage) {
  if (steps_per_period < 1) throw std::invalid_argument("SimRobot: steps_per_period must be >= 1");
  if (!(bus_voltage > 0.0)) throw std::invalid_argument("SimRobot: bus_voltage must be > 0");
}

Status SimRobot::Init() {
  initialised_ = true;
  return Status::Ok();
}

Status SimRobot::Enable() {
  if (!initialised_) return {StatusCode::kNotReady, "SimRobot: Enable before Init"};
  enabled_ = true;
  t0_ = sim_->time();
  power_ = 0.0;
  report_ = sim::StepReport{};
  return Status::Ok();
}

Status SimRobot::Read(Sensors* out) {
  if (!enabled_) return {StatusCode::kNotReady, "SimRobot: Read while disabled"};
  const sim::Sensors& s = sim_->sensors();
  const sim::ModelParams& model = sim_->params();
  out->time = s.time - t0_;
  out->q = s.q;
  out->q_dot = s.q_dot;
  out->motor = s.motor;
  out->motor_rate = s.motor_rate;
  out->current = MotorCurrents(model, bus_voltage_, s.motor_torque);
  out->bus_voltage = bus_voltage_;
  out->bus_current = power_ / bus_voltage_;
  for (int leg = 0; leg < sim::kNumLegs; ++leg) {
    out->contact[leg] = s.contact[leg].touching;
    out->foot[leg] = s.foot[leg];
  }
  out->electrical_power = power_;
  out->illegal_contact = report_.illegal_contact;
  out->non_finite = report_.non_finite;
  return Status::Ok();
}

Status SimRobot::Write(const Commands& commands) {
  if (!enabled_) return {StatusCode::kNotReady, "SimRobot: Write while disabled"};
  // Sum of max(0, P_el) over the period's steps, then its mean.
  double positive = 0.0;
  report_ = sim::StepReport{};
  for (int k = 0; k < steps_per_period_; ++k) {
    const sim::StepReport r = sim_->Step(commands.torque);
    const double p = sim_->sensors().electrical_power;
    positive += p > 0.0 ? p : 0.0;
    report_.torque_limited = report_.torque_limited || r.torque_limited;
    if (r.illegal_contact && !report_.illegal_contact) {
      report_.illegal_contact = true;
      report_.illegal_body = r.illegal_body;
    }
    report_.non_finite = report_.non_finite || r.non_finite;
    if (!r.ok()) break;
  }
  power_ = positive / steps_per_period_;
  return Status::Ok();
}

Status SimRobot::Disable() {
  enabled_ = false;
  return Status::Ok();
}

}  // namespace ramone::control

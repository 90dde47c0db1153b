#include "control/disturbance.h"

#include <stdexcept>
#include <string>

#include "proto/field_ranges.h"
#include "sim/kinematics.h"

namespace ramone::control {
namespace {

double Scale(bool has, double v) { return has ? v : 1.0; }

}  // namespace

sim::ModelParams ModelForScenario(const sim::ModelParams& base, const pb::Scenario& s) {
  wire::CheckRanges(s, "scenario.");
  sim::ModelParams m = base;
  const double mass = Scale(s.has_main_body_mass_scale(), s.main_body_mass_scale());
  m.main_body_mass *= mass;
  m.main_body_inertia *= mass;
  m.ground_stiffness *= Scale(s.has_ground_stiffness_scale(), s.ground_stiffness_scale());
  m.ground_damping *= Scale(s.has_ground_damping_scale(), s.ground_damping_scale());
  if (s.has_friction()) m.friction = s.friction();
  if (s.has_time_step()) m.time_step = s.time_step();
  try {
    sim::Validate(m);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("scenario: the perturbed model: ") + e.what());
  }
  return m;
}

Disturbance DisturbanceFromScenario(const pb::Scenario& s) {
  wire::CheckRanges(s, "scenario.");
  Disturbance d;
  d.initial_speed_scale = Scale(s.has_initial_speed_scale(), s.initial_speed_scale());
  d.initial_pitch_offset = s.initial_pitch_offset();
  d.push_time = s.push_time();
  d.push_duration = s.push_duration();
  d.push_force = s.push_force();
  d.encoder_noise = s.encoder_noise();
  d.rate_noise = s.rate_noise();
  d.noise_seed = s.noise_seed();
  d.sensor_delay_steps = s.sensor_delay_steps();
  return d;
}

sim::RobotState PerturbInitialState(const sim::RobotState& state, const Disturbance& d) {
  sim::RobotState s = state;
  const double k = d.initial_speed_scale;
  if (k != 1.0) {
    s.q_dot.x *= k;
    s.q_dot.y *= k;
    s.q_dot.pitch *= k;
    for (int i = 0; i < sim::kNumActuators; ++i) {
      s.q_dot.joint[i] *= k;
      s.motor_rate[i] *= k;
    }
  }
  if (d.initial_pitch_offset != 0.0) {
    // Thigh angle in the world = pitch + hip: keep it, so the legs do not move.
    s.q.pitch += d.initial_pitch_offset;
    for (int leg = 0; leg < sim::kNumLegs; ++leg) {
      const int hip = sim::ActuatorIndex(leg, sim::kHip);
      s.q.joint[hip] -= d.initial_pitch_offset;
      s.motor[hip] -= d.initial_pitch_offset;
    }
  }
  return s;
}

SensorLayer::SensorLayer(const sim::ModelParams& model, const Disturbance& d)
    : model_(model), d_(d), noise_(d.noise_seed) {}

const Sensors& SensorLayer::Read(const Sensors& truth) {
  if (d_.nominal_sensors()) return truth;
  current_ = truth;
  if (d_.encoder_noise > 0.0 || d_.rate_noise > 0.0) {
    const double a = d_.encoder_noise, r = d_.rate_noise;
    current_.q.pitch += a * noise_.Normal();
    current_.q_dot.pitch += r * noise_.Normal();
    for (int i = 0; i < sim::kNumActuators; ++i) {
      current_.q.joint[i] += a * noise_.Normal();
      current_.motor[i] += a * noise_.Normal();
      current_.q_dot.joint[i] += r * noise_.Normal();
      current_.motor_rate[i] += r * noise_.Normal();
    }
    current_.foot = sim::FootCentres(model_, current_.q);
  }
  if (d_.sensor_delay_steps == 0) return current_;
  // One step late: the previous step's reading (the first reading stands in for the one before).
  out_ = has_previous_ ? previous_ : current_;
  previous_ = current_;
  has_previous_ = true;
  return out_;
}

}  // namespace ramone::control

namespace ramone::control {

DisturbedRobot::DisturbedRobot(RobotInterface* inner, sim::Simulation* sim,
                               const sim::ModelParams& model, const Disturbance& d)
    : inner_(inner), sim_(sim), d_(d), layer_(model, d) {}

Status DisturbedRobot::Enable() {
  periods_ = 0;
  return inner_->Enable();
}

Status DisturbedRobot::Read(Sensors* sensors) {
  const Status status = inner_->Read(&truth_);
  if (!status.ok()) return status;
  *sensors = layer_.Read(truth_);
  return status;
}

Status DisturbedRobot::Write(const Commands& commands) {
  if (sim_ != nullptr && d_.pushes()) {
    const double t = static_cast<double>(periods_) * inner_->period();
    const bool on = t >= d_.push_time && t < d_.push_time + d_.push_duration;
    sim_->SetExternalForce(on ? d_.push_force : 0.0);
  }
  ++periods_;
  return inner_->Write(commands);
}

Status DisturbedRobot::Disable() {
  if (sim_ != nullptr) sim_->SetExternalForce(0.0);
  return inner_->Disable();
}

}  // namespace ramone::control

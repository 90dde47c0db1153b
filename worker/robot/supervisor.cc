#include "worker/robot/supervisor.h"

#include <spdlog/spdlog.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "control/drive_electrics.h"
#include "worker/robot/clock.h"

namespace ramone::robot {

using control::Status;
using control::StatusCode;

const char* SafetyEventName(SafetyEventKind kind) {
  switch (kind) {
    case SafetyEventKind::kWatchdog:
      return "watchdog";
    case SafetyEventKind::kJointLimit:
      return "joint limit";
    case SafetyEventKind::kCurrentLimit:
      return "current limit";
    case SafetyEventKind::kPitchLimit:
      return "pitch limit";
    case SafetyEventKind::kEmergencyStop:
      return "emergency stop";
    case SafetyEventKind::kRobotFault:
      return "robot fault";
    case SafetyEventKind::kLinkError:
      return "link error";
    case SafetyEventKind::kCommandClipped:
      return "command clipped";
    case SafetyEventKind::kHeightLimit:
      return "height limit";
    case SafetyEventKind::kJointRateLimit:
      return "joint rate limit";
    case SafetyEventKind::kDeflectionLimit:
      return "spring deflection limit";
  }
  return "unknown";
}

SafetyBounds BoundsFor(const sim::ModelParams& model, const SafetyLimits& limits) {
  auto require = [](bool ok, const char* field) {
    if (!ok)
      throw std::invalid_argument(std::string("safety limits: ") + field + " is out of range");
  };
  require(std::isfinite(limits.joint_margin_rad) && limits.joint_margin_rad >= 0,
          "joint_margin_rad");
  require(std::isfinite(limits.current_factor) && limits.current_factor > 0, "current_factor");
  require(std::isfinite(limits.max_pitch_rad) && limits.max_pitch_rad > 0, "max_pitch_rad");
  require(std::isfinite(limits.watchdog_s) && limits.watchdog_s > 0, "watchdog_s");
  require(limits.min_height_fraction > 0 && limits.min_height_fraction < 1, "min_height_fraction");
  require(std::isfinite(limits.height_margin_m) && limits.height_margin_m >= 0, "height_margin_m");
  require(std::isfinite(limits.joint_rate_factor) && limits.joint_rate_factor > 0,
          "joint_rate_factor");
  require(std::isfinite(limits.deflection_factor) && limits.deflection_factor > 0,
          "deflection_factor");
  SafetyBounds b;
  for (int i = 0; i < 4; ++i) {
    const bool hip = i % 2 == sim::kHip;
    const sim::ActuatorParams& a = hip ? model.hip : model.knee;
    b.joint_lo[i] = (hip ? model.hip_min : model.knee_min) - limits.joint_margin_rad;
    b.joint_hi[i] = (hip ? model.hip_max : model.knee_max) + limits.joint_margin_rad;
    b.max_torque[i] = a.torque_limit();
    b.max_joint_rate[i] = limits.joint_rate_factor * a.no_load_speed;
    // The deflection at which the spring's torque equals the torque limit.
    double held = a.torque_limit() / a.spring_stiffness;
    if (!hip) {
      const sim::KneeSpring& k = model.knee_spring;
      const double small_torque = k.stiffness_small * k.small_deflection;
      held = a.torque_limit() <= small_torque
                 ? a.torque_limit() / k.stiffness_small
                 : k.small_deflection + (a.torque_limit() - small_torque) / a.spring_stiffness;
    }
    b.max_deflection[i] = limits.deflection_factor * held;
  }
  const double leg = model.thigh_length + model.shank_length + model.foot_radius;
  b.min_height = limits.min_height_fraction * leg;
  b.max_height = leg + limits.height_margin_m;
  return b;
}

SafetySupervisor::SafetySupervisor(control::RobotInterface* inner, const sim::ModelParams& model,
                                   const SafetyLimits& limits, const std::atomic<bool>* estop,
                                   const std::array<double, 4>& torque_constant)
    : inner_(inner),
      limits_(limits),
      estop_(estop),
      bounds_(BoundsFor(model, limits)),
      torque_constant_(torque_constant) {
  for (int i = 0; i < 4; ++i) {
    max_current_[i] = limits.current_factor * bounds_.max_torque[i] / torque_constant[i];
  }
  events_.reserve(64);
}

double SafetySupervisor::WallSinceEnable() const {
  return static_cast<double>(MonotonicNs() - enable_ns_) * 1e-9;
}

Status SafetySupervisor::Enable() {
  stopped_ = false;
  stop_status_ = Status::Ok();
  events_.clear();
  clipped_ = {};
  last_sent_ = {};
  last_time_ = 0.0;
  stop_wall_s_ = -1.0;
  enable_ns_ = MonotonicNs();
  if (estop_ != nullptr && estop_->load()) {
    return Stop(SafetyEventKind::kEmergencyStop, -1, 0.0,
                {StatusCode::kFault, "emergency stop engaged"});
  }
  return inner_->Enable();
}

Status SafetySupervisor::Stop(SafetyEventKind kind, int actuator, double value,
                              const Status& status) {
  // Motors off first, then the bookkeeping.
  control::Commands zero;
  inner_->Write(zero);
  inner_->Disable();
  last_sent_ = zero;
  stop_wall_s_ = WallSinceEnable();
  stopped_ = true;
  stop_status_ = status;
  if (events_.size() < events_.capacity()) {
    events_.push_back({last_time_, stop_wall_s_, kind, actuator, value});
  }
  spdlog::warn("safety stop: {} (actuator {}, value {:.4g}) at robot time {:.4f} s",
               SafetyEventName(kind), actuator, value, last_time_);
  return status;
}

Status SafetySupervisor::Read(control::Sensors* s) {
  if (stopped_) return stop_status_;
  if (estop_ != nullptr && estop_->load(std::memory_order_relaxed)) {
    return Stop(SafetyEventKind::kEmergencyStop, -1, 0.0, {StatusCode::kFault, "emergency stop"});
  }
  const Status st = inner_->Read(s);
  if (!st.ok()) {
    const SafetyEventKind kind = st.code == StatusCode::kTimeout ? SafetyEventKind::kWatchdog
                                 : st.code == StatusCode::kFault ? SafetyEventKind::kRobotFault
                                                                 : SafetyEventKind::kLinkError;
    return Stop(kind, -1, 0.0, st);
  }
  last_time_ = s->time;
  for (int i = 0; i < 4; ++i) {
    const double a = s->q.joint[i];
    if (!(a >= bounds_.joint_lo[i] && a <= bounds_.joint_hi[i])) {
      return Stop(SafetyEventKind::kJointLimit, i, a, {StatusCode::kFault, "joint limit"});
    }
  }
  for (int i = 0; i < 4; ++i) {
    const double w = s->q_dot.joint[i];
    if (!(std::abs(w) <= bounds_.max_joint_rate[i])) {
      return Stop(SafetyEventKind::kJointRateLimit, i, w, {StatusCode::kFault, "joint rate limit"});
    }
  }
  for (int i = 0; i < 4; ++i) {
    const double d = s->motor[i] - s->q.joint[i];
    if (!(std::abs(d) <= bounds_.max_deflection[i])) {
      return Stop(SafetyEventKind::kDeflectionLimit, i, d,
                  {StatusCode::kFault, "spring deflection limit"});
    }
  }
  for (int i = 0; i < 4; ++i) {
    if (!(std::abs(s->current[i]) <= max_current_[i])) {
      return Stop(SafetyEventKind::kCurrentLimit, i, s->current[i],
                  {StatusCode::kFault, "current limit"});
    }
  }
  if (!(std::abs(s->q.pitch) <= limits_.max_pitch_rad)) {
    return Stop(SafetyEventKind::kPitchLimit, -1, s->q.pitch, {StatusCode::kFault, "pitch limit"});
  }
  if (!(s->q.y >= bounds_.min_height && s->q.y <= bounds_.max_height)) {
    return Stop(SafetyEventKind::kHeightLimit, -1, s->q.y, {StatusCode::kFault, "height limit"});
  }
  return Status::Ok();
}

Status SafetySupervisor::Write(const control::Commands& commands) {
  if (stopped_) return stop_status_;
  control::Commands c = commands;
  for (int i = 0; i < 4; ++i) {
    const double max_torque = bounds_.max_torque[i];
    if (!std::isfinite(c.torque[i])) c.torque[i] = 0.0;
    if (std::abs(c.torque[i]) > max_torque) {
      c.torque[i] = std::copysign(max_torque, c.torque[i]);
      if (!clipped_[i] && events_.size() < events_.capacity()) {
        clipped_[i] = true;
        events_.push_back({last_time_, WallSinceEnable(), SafetyEventKind::kCommandClipped, i,
                           commands.torque[i]});
      }
    }
  }
  const Status st = inner_->Write(c);
  if (!st.ok()) return Stop(SafetyEventKind::kLinkError, -1, 0.0, st);
  last_sent_ = c;
  return Status::Ok();
}

}  // namespace ramone::robot

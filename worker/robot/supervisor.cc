#include "worker/robot/supervisor.h"

#include <spdlog/spdlog.h>

#include <cmath>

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
  }
  return "unknown";
}

SafetySupervisor::SafetySupervisor(control::RobotInterface* inner, const sim::ModelParams& model,
                                   const SafetyLimits& limits, const std::atomic<bool>* estop,
                                   const std::array<double, 4>& torque_constant)
    : inner_(inner), limits_(limits), estop_(estop), torque_constant_(torque_constant) {
  for (int i = 0; i < 4; ++i) {
    const bool hip = i % 2 == sim::kHip;
    lo_[i] = (hip ? model.hip_min : model.knee_min) - limits.joint_margin_rad;
    hi_[i] = (hip ? model.hip_max : model.knee_max) + limits.joint_margin_rad;
    const double torque_limit = hip ? model.hip.torque_limit() : model.knee.torque_limit();
    max_current_[i] = limits.current_factor * torque_limit / torque_constant[i];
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
    if (!(a >= lo_[i] && a <= hi_[i])) {
      return Stop(SafetyEventKind::kJointLimit, i, a, {StatusCode::kFault, "joint limit"});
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
  return Status::Ok();
}

Status SafetySupervisor::Write(const control::Commands& commands) {
  if (stopped_) return stop_status_;
  control::Commands c = commands;
  for (int i = 0; i < 4; ++i) {
    const double max_torque = max_current_[i] / limits_.current_factor * torque_constant_[i];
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

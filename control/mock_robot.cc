#include "control/mock_robot.h"

namespace ramone::control {

MockRobot::MockRobot(double period, double torque_constant)
    : period_(period), torque_constant_(torque_constant) {}

Status MockRobot::Init() {
  initialised_ = true;
  return Status::Ok();
}

Status MockRobot::Enable() {
  if (!initialised_) return {StatusCode::kNotReady, "MockRobot: Enable before Init"};
  enabled_ = true;
  ++enables_;
  state.time = 0.0;
  return Status::Ok();
}

Status MockRobot::Read(Sensors* sensors) {
  if (!enabled_) return {StatusCode::kNotReady, "MockRobot: Read while disabled"};
  ++reads_;
  if (fail_read_at > 0 && reads_ >= fail_read_at) return fail_status;
  *sensors = state;
  return Status::Ok();
}

Status MockRobot::Write(const Commands& commands) {
  if (!enabled_) return {StatusCode::kNotReady, "MockRobot: Write while disabled"};
  ++writes_;
  if (fail_write_at > 0 && writes_ >= fail_write_at) return fail_status;
  written_.push_back(commands);
  for (int i = 0; i < sim::kNumActuators; ++i) {
    state.current[i] = commands.torque[i] / torque_constant_;
  }
  state.time += period_;
  if (on_write) on_write(this);
  return Status::Ok();
}

Status MockRobot::Disable() {
  enabled_ = false;
  ++disables_;
  return Status::Ok();
}

}  // namespace ramone::control

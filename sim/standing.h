#pragma once

#include "sim/model_params.h"
#include "sim/simulation.h"
#include "sim/state.h"
#include "sim/trace_writer.h"

namespace ramone::sim {

// A standing pose: pitch 0, both knees at `knee` (rad, negative), hips chosen so that foot 0
// is `foot_spread` / 2 ahead of the hip and foot 1 as far behind it, hip height such that both
// feet rest on the ground. Throws std::invalid_argument when the spread cannot be reached.
Configuration StandingPose(const ModelParams& params, double foot_spread, double knee);

// Motor position hold, u = kp (phi_ref - phi) - kd phi_dot per actuator (N m/rad, N m s/rad).
struct HoldGains {
  double kp = 150.0;
  double kd = 8.0;
};
ActuatorArray HoldTorque(const Sensors& sensors, const ActuatorArray& phi_ref,
                         const HoldGains& gains);

// Drop-and-stand: the robot in StandingPose lifted by drop_height, at rest, motors at the
// joint angles and holding them with `gains` (zero gains: no motor torque, the robot
// collapses) for `duration`. Stops early at an illegal contact or a non-finite state when
// stop_on_fall is set. Writes every `trace_every`-th step to `trace` when given.
struct DropConfig {
  double foot_spread = 0.20;  // m
  double knee = -0.4;         // rad
  double drop_height = 0.02;  // m
  double duration = 2.0;      // s
  HoldGains gains;
  bool stop_on_fall = false;
  int trace_every = 10;
};

struct DropResult {
  double time = 0.0;             // s simulated
  bool fell = false;             // an illegal contact happened
  double fall_time = -1.0;       // s of the first illegal contact, -1 if none
  Body fall_body = Body::kNone;  // the body of the first illegal contact
  bool non_finite = false;
  double max_penetration_end = 0.0;  // m, over the last 0.5 s, both feet
  double max_speed_end = 0.0;        // m/s, largest body COM speed over the last 0.5 s
  RobotState final_state;
  bool both_feet_down = false;  // at the end
};

DropResult RunDrop(Simulation* sim, const DropConfig& config, TraceWriter* trace = nullptr);

}  // namespace ramone::sim

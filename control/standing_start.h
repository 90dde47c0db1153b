#pragma once

#include <array>

#include "control/gait_library.h"
#include "control/hzd_controller.h"
#include "control/robot_interface.h"
#include "sim/model_params.h"
#include "sim/state.h"

namespace ramone::control {

// The standing start: an episode that begins with the robot standing still, as a trial on
// the robot must, and brings it up to the gait's speed before the walking controller takes
// over. Used identically in simulation and on the robot (docs/hardware.md).
//
// The plan, from the gait's periodic initial state Q0 (s = 0, leg 0 in stance):
//   feet      foot 0 where Q0 has it (on the ground); foot 1 at Q0's swing-foot x, on the
//             ground. Both stay there during the start-up.
//   pose      hip at x_s = x_0 - push_fraction (x_0 - x_1) (x_0: Q0's hip x, x_1: foot 1's x),
//             at Q0's pitch and hip height (lowered so that no knee is straighter than
//             min_knee_bend at x_s or x_0), joint angles by inverse kinematics to the feet;
//             the robot is placed there at rest with the motors at the joints.
//   settle    for settle_s the motors hold the pose's joint angles.
//   push      the hip reference moves from x_s to x_0 with constant acceleration
//             a = v_0^2 / (2 (x_0 - x_s)), reaching Q0's speed v_0 at x_0 after
//             T = 2 (x_0 - x_s) / v_0; height and pitch held; joint references r(t) by inverse
//             kinematics, r_dot by central differences.
//   hand-over the walking controller takes over (Reset, leg 0 in stance) at the first period
//             with the measured hip past x_0 relative to the measured foot 0, or at
//             settle_s + T + handover_timeout_s.
// Motor law during the start-up, as the walking controller's: u = k (r - phi) + d (r_dot -
// phi_dot) with the candidate's k_hip / k_knee and d = 2 zeta sqrt(k J).
struct StandingStartParams {
  double push_fraction = 0.5;  // share of the rear foot's distance to x_0 pushed over
  double settle_s = 0.3;
  double handover_timeout_s = 0.5;
  double min_knee_bend = 0.3;  // rad: no leg straighter than this during the start-up
};

struct StandingStartPlan {
  sim::Configuration pose;                      // the standing pose (hip x = x_s)
  std::array<sim::Vec2, sim::kNumLegs> feet{};  // foot centres on the ground
  double x_switch = 0.0;                        // x_0
  double speed = 0.0;                           // v_0
  double accel = 0.0;                           // a
  double push_time = 0.0;                       // T
  double hip_offset_switch = 0.0;               // x_0 - foot 0's x (the gait's hip_offset_start)
  StandingStartParams params;
};

// Throws std::invalid_argument when the gait's initial state gives no standing pose (a foot
// out of reach, the rear foot not behind the hip, v_0 <= 0).
StandingStartPlan PlanStandingStart(const sim::ModelParams& model, const Gait& gait,
                                    const StandingStartParams& params = {});

// The plan's standing pose at rest, motors at the joints.
sim::RobotState StandingStartState(const StandingStartPlan& plan);

// The start-up phase's controller. No allocation.
class StartupController {
 public:
  StartupController(const sim::ModelParams& model, const StandingStartPlan& plan,
                    const Gains& gains, const ControllerParams& params = {});
  // Commands for time t (s since the episode began) from the readings. Returns true once the
  // walking controller should take over (then u is not set).
  bool Update(const Sensors& sensors, double t, sim::ActuatorArray* u);
  // Joint references at time t (for tests).
  sim::ActuatorArray Reference(double t) const;

 private:
  double HipX(double t) const;
  const sim::ModelParams& model_;
  StandingStartPlan plan_;
  Gains gains_;
  double d_hip_ = 0.0, d_knee_ = 0.0;
};

}  // namespace ramone::control

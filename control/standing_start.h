#pragma once

#include <array>
#include <optional>

#include "control/gait_library.h"
#include "control/hzd_controller.h"
#include "control/robot_interface.h"
#include "sim/model_params.h"
#include "sim/state.h"

namespace ramone::control {

// The standing start: an episode that begins with the robot standing still, as a trial on
// the robot must, and brings it into the gait's step before the walking controller takes
// over. Used identically in simulation and on the robot (docs/hardware.md).
//
// The plan, from the gait (leg 0 the first stance leg, leg 1 the first swing leg):
//   hand-over  the configuration the gait's stance references give at phase s_h
//              (handover_phase): pitch = the gait's pitch, leg 0's joints B_sh(s_h), B_sk(s_h),
//              foot 0 on the ground at x = 0. Its hip offset p_h = x_h - x_foot0.
//   feet       foot 0 there; foot 1 on the ground rear_offset behind the standing hip.
//   pose       hip at x_s = x_h - push_distance at the hand-over's pitch and height (lowered
//              where a knee would be straighter than min_knee_bend anywhere on the push), the
//              joint angles by inverse kinematics to the feet; at rest, motors at the joints.
//   settle     for settle_s the motors hold the pose.
//   push       the hip reference moves from x_s to x_h with constant acceleration, reaching
//              v_h = handover_speed x the gait's speed at x_h; height and pitch held; joint
//              references r(t) by inverse kinematics, r_dot by central differences.
//   hand-over  the walking controller takes over (leg 0 in stance, its phase continued at s_h:
//              HzdController::Reset with p_td from s_h and p_h) at the first period with the
//              measured hip offset past p_h, or at settle_s + T + handover_timeout_s.
// The speed ramp, above max_direct_speed (where a push from rest cannot reach the fast gait's
// long steps): the start-up is the one of the gait at max_direct_speed (StandingStartGait),
// the walking controller takes over on that gait with that desired speed, and every step after
// the hand-over raises the desired speed by ramp_step (the step beginning at each touchdown
// walks the library's gait nearest its desired speed, HzdController::SetGaitAtNextTouchdown)
// until it is the episode's. Up to max_direct_speed there is no ramp.
// The restart (PlanRestart): the same plan from a walk that stopped, with the feet where they are
// and the push from where the hip is, so that a step that rolled back over its stance foot and
// landed its swing foot behind is started again rather than left standing until the stall.
// Motor law during the start-up: u = u_ff + k (r + delta - phi) + d (r_dot - phi_dot), with
// the candidate's k_hip / k_knee, d = 2 zeta sqrt(k J), and a quasi-static feed-forward
// (StaticJointTorques): u_ff the joint torques that hold the reference pose against gravity
// and the push's acceleration with both feet on the ground, delta the spring deflection that
// carries u_ff (so the joints, not the motors, reach the references).
struct StandingStartParams {
  double handover_phase = 0.3;  // s_h, phase of the first step at the hand-over
  double push_distance = 0.04;  // m, hip travel of the push
  double rear_offset = 0.05;    // m, rear foot behind the standing hip
  double handover_speed = 1.3;  // v_h as a multiple of the gait's speed
  double settle_s = 0.3;
  double handover_timeout_s = 0.5;
  double min_knee_bend = 0.3;     // rad: no leg straighter than this during the start-up
  bool feed_forward = true;       // u_ff and delta as above (false: plain motor position loops)
  double max_direct_speed = 0.9;  // m/s: the fastest desired speed started without a ramp
  double ramp_step = 0.05;        // m/s of desired speed more per step on the ramp
};

// The desired speed the walking controller takes over with: min(desired, max_direct_speed).
double StandingStartSpeed(double desired_speed, const StandingStartParams& params = {});
// The gait whose standing start an episode at desired_speed begins with: the library's gait
// for StandingStartSpeed(desired_speed).
const Gait& StandingStartGait(const GaitLibrary& library, double desired_speed,
                              const StandingStartParams& params = {});
// The ramp's next step: min(desired_speed, speed + ramp_step).
double NextRampSpeed(double speed, double desired_speed, const StandingStartParams& params = {});

struct StandingStartPlan {
  int lead_leg = 0;                             // the first step's stance leg
  double start_time = 0.0;                      // episode time (s) the start-up begins at
  sim::Configuration pose;                      // the standing pose (hip x = x_s)
  std::array<sim::Vec2, sim::kNumLegs> feet{};  // foot centres on the ground
  double x_switch = 0.0;                        // x_h
  double speed = 0.0;                           // v_h
  double accel = 0.0;                           // a
  double push_time = 0.0;                       // T
  double hip_offset_switch = 0.0;               // p_h = x_h - the lead foot's x
  double phase_switch = 0.0;                    // s_h
  double p_td = 0.0;                            // the first step's p_td for the hand-over
  StandingStartParams params;
};

// Throws std::invalid_argument when the gait gives no standing pose (a foot out of reach,
// v_h <= 0, parameters out of range).
StandingStartPlan PlanStandingStart(const sim::ModelParams& model, const Gait& gait,
                                    const StandingStartParams& params = {});

// The least push of a restart (m): a hip closer to its hand-over than this is not restarted.
inline constexpr double kMinRestartPush = 0.01;

// The restart: the standing start's plan from where a walk stopped in double support, for an
// episode with EpisodeConfig.restart_max_speed (control/episode_params.h). The feet are where
// they are (lead_leg's ahead at lead_foot_x, the other's behind at rear_foot_x), the pose's hip
// at hip_x, and the push takes it to the gait's hand-over ahead of the lead foot, x_h =
// lead_foot_x + p_h, as a standing start's would, at once (no settle) from episode time `time`.
// None when the hip is not between the feet, is less than kMinRestartPush behind x_h, or a
// foot is out of reach; throws std::invalid_argument for parameters out of range or a leg that
// is neither 0 nor 1.
std::optional<StandingStartPlan> PlanRestart(const sim::ModelParams& model, const Gait& gait,
                                             int lead_leg, double lead_foot_x, double rear_foot_x,
                                             double hip_x, double time,
                                             const StandingStartParams& params = {});

// The plan's standing pose at rest, motors at the joints.
sim::RobotState StandingStartState(const StandingStartPlan& plan);

// Joint torques (positive increases the joint angle) that hold configuration q quasi-statically
// with both feet on the ground while the whole robot accelerates at (accel_x, 0): the ground
// forces F_i = lambda_i (c - p_i) point from each foot centre p_i at the centre of mass c
// (no pitch moment), sum M (accel_x, g), lambda_i >= 0 (a foot that would pull carries
// nothing); per leg tau = dV/dq - J^T F with V the leg's potential (gravity and the inertial
// force of the acceleration) and J the foot's Jacobian, the main body fixed.
sim::ActuatorArray StaticJointTorques(const sim::ModelParams& model, const sim::Configuration& q,
                                      double accel_x);

// The motor-minus-joint deflection of the actuator's spring carrying torque tau at rest
// (hip: tau / k; knee: the nonlinear spring's inverse).
double SpringDeflectionFor(const sim::ModelParams& model, int joint, double tau);

// The start-up phase's controller. No allocation.
class StartupController {
 public:
  StartupController(const sim::ModelParams& model, const StandingStartPlan& plan,
                    const Gains& gains, const ControllerParams& params = {});
  // Commands for time t (s since the episode began; the plan's start_time is the settle's
  // beginning) from the readings. Returns true once the walking controller should take over
  // (then u is not set).
  bool Update(const Sensors& sensors, double t, sim::ActuatorArray* u);
  // Joint references at time t (for tests).
  sim::ActuatorArray Reference(double t) const;
  const StandingStartPlan& plan() const { return plan_; }

 private:
  double HipX(double t) const;
  double Accel(double t) const;
  const sim::ModelParams& model_;
  StandingStartPlan plan_;
  Gains gains_;
  double d_hip_ = 0.0, d_knee_ = 0.0;
};

}  // namespace ramone::control

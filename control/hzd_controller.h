#pragma once

#include "control/gains.h"
#include "control/gait_library.h"
#include "control/robot_interface.h"
#include "control/start_push.h"
#include "proto/episode.pb.h"
#include "sim/model_params.h"
#include "sim/state.h"

namespace ramone::control {

// Fixed controller constants (not tuned).
struct ControllerParams {
  double damping_ratio = 0.7;    // motor loop damping d = 2 zeta sqrt(k J) per joint
  double pitch_feedback = 1.0;   // c: share of the pitch error moved into the hip references
  double touchdown_phase = 0.5;  // a swing-foot contact counts as touchdown only for s >= this
  double min_phase_span = 0.3;   // p_end - p_td is clamped below at this fraction of a step
  StartPush start_push;          // the episode's (control/start_push.h); off by default
  // v of the foot placement: the last step's mean hip speed, or this step's so far, the latter
  // at desired speeds up to foot_placement_max_speed (m/s)
  pb::FootPlacementSpeed foot_placement = pb::FOOT_PLACEMENT_LAST_STEP;
  double foot_placement_max_speed = 1.5;
  // With FOOT_PLACEMENT_THIS_STEP, a step's own mean speed counts once it has lasted this long
  // (s); before, the last step's. A tenth of the 0.5 s steps at 1 m/s: the running mean of the
  // first few control periods is the touchdown's instantaneous speed, not the step's.
  double min_step_time_s = 0.05;
};

// HZD-style walking controller (Westervelt, Grizzle and Koditschek 2003). The joints follow
// references that are functions of the phase s (control/gait_library.h), not of time.
//
// Per control step (0.5 ms), with stance leg st and swing leg sw:
//   p = x_hip - x_foot[st],  s = (p - p_td) / max(p_end - p_td, min_phase_span * L)
//   s_dot = x_hip_dot / max(p_end - p_td, min_phase_span * L)
//   stance hip   r = B_sh(s) + c (theta - theta_g)        theta_g: the gait's pitch
//                  (leaned by the start push in the first step and by the step recovery in
//                  the later ones, control/start_push.h)
//   stance knee  r = B_sk(s)
//   swing hip    r = B_wh(s) - c (theta - theta_g) + k_fp (v - v_des) s
//                  v: the mean hip speed of the last step (FOOT_PLACEMENT_LAST_STEP, the
//                  default), or of this step so far (FOOT_PLACEMENT_THIS_STEP, at desired
//                  speeds up to foot_placement_max_speed), so that the foot lands by the speed
//                  of the step it ends rather than the one before
//   swing knee   r = B_wk(s) - k_fc b(s),  b(s) = 27/4 s^2 (1 - s)   (b(2/3) = 1, b(0)=b(1)=0)
//                  (+ the start push in the first step, the step recovery later,
//                  control/start_push.h)
//   motor torque u = k (r - phi) + d (r_dot - phi_dot),  k = k_hip or k_knee,
//                d = 2 zeta sqrt(k J),  r_dot = B'(s) s_dot (+/- c theta_dot at the hips)
// (J the motor's inertia). With c = 1 the stance hip holds the main body at the gait's pitch
// and the swing hip follows its reference relative to a body at that pitch, whatever the
// body's actual pitch.
// A touchdown is a ground contact of the swing foot ahead of the stance foot with
// s >= touchdown_phase; the legs then swap roles and p_td is measured anew. On the first
// step v = v_des (no correction, with either foot placement) and p_td is measured at Reset. A gait
// and desired speed set with SetGaitAtNextTouchdown take over at the next touchdown, for the step
// it begins (the standing start's speed ramp, control/standing_start.h).
//
// The object holds only what Reset sets and Update advances; no allocation.
class HzdController {
 public:
  HzdController(const sim::ModelParams& model, const Gait& gait, const Gains& gains,
                double desired_speed, const ControllerParams& params = {});

  // Starts a step with `stance_leg` in stance, from the sensors at the episode's start.
  void Reset(const Sensors& sensors, int stance_leg);
  // The same, continuing a step already under way: p_td is given (the standing start's
  // hand-over, control/standing_start.h), so the phase starts where the gait has the hip. No
  // start lean in such a step (control/start_push.h).
  void Reset(const Sensors& sensors, int stance_leg, double p_td);

  // Computes the four motor commands from this step's sensors (the robot interface's: it reads
  // the planarizer's x, pitch and rates, the motor encoders, the foot switches and the
  // forward-kinematics foot centres). Returns true when a touchdown
  // was detected (the legs have swapped before computing u).
  bool Update(const Sensors& sensors, sim::ActuatorArray* u);

  // From the next touchdown on: `gait` (which must outlive the controller) and desired_speed.
  void SetGaitAtNextTouchdown(const Gait& gait, double desired_speed);

  int stance_leg() const { return stance_leg_; }
  double desired_speed() const { return desired_speed_; }
  const Gait& gait() const { return *gait_; }
  double phase() const { return phase_; }
  double last_step_speed() const { return step_speed_; }

  // The foot-clearance bump b(s).
  static double ClearanceBump(double s);

 private:
  // v of the foot placement at these sensors (ControllerParams::foot_placement).
  double FootPlacementSpeed(const Sensors& sensors) const;

  const Gait* gait_;
  Gains gains_;
  double desired_speed_;
  const Gait* next_gait_ = nullptr;  // SetGaitAtNextTouchdown's, until that touchdown
  double next_speed_ = 0.0;
  ControllerParams params_;
  double d_hip_ = 0.0, d_knee_ = 0.0;

  int stance_leg_ = 0;
  double p_td_ = 0.0;
  double step_start_time_ = 0.0;
  double step_start_x_ = 0.0;
  double step_speed_ = 0.0;
  bool first_step_ = true;  // no touchdown since Reset
  double phase_ = 0.0;
  double push_ = 0.0;  // rad, this step's knee push amplitude (start push or step recovery)
  double lean_ = 0.0;  // rad, this step's lean amplitude (start push or step recovery)
};

}  // namespace ramone::control

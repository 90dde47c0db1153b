#pragma once

#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include "control/robot_interface.h"
#include "sim/model_params.h"

namespace ramone::robot {

// Limits the supervisor enforces, each derived from the model (SafetySupervisor::Bounds):
//   joint angles    the model's ranges widened by joint_margin_rad;
//   currents        current_factor times the current of the motor's torque limit
//                   (torque_limit / k_t);
//   pitch           |main body pitch| <= max_pitch_rad (the default fall rule is 0.9 rad);
//   body height     the planarizer's y (the hip axis) within
//                   [min_height_fraction * L, L + height_margin_m], L = thigh + shank + foot
//                   radius, the hip's height with the leg straight: below, the main body is
//                   about to hit the ground (the default fall rule, 0.25 m, and the robot
//                   worker's floor for it, 0.20 m, come first); above, the robot is off the
//                   ground or the reading is wrong;
//   joint rates     |joint angular velocity| <= joint_rate_factor times the motor's no-load
//                   speed omega_0 (the motor side is bounded by (1 - c_lim) omega_0; the joint
//                   may swing faster through its spring, but not by this much);
//   spring          |motor - joint angle| (the SEA's deflection) <= deflection_factor times the
//                   deflection at which the spring holds the motor's torque limit (hip
//                   tau_lim / k; knee beta_small + (tau_lim - k1 beta_small) / k2 past its small
//                   deflection, sim/model_params.h): beyond it something other than the motor
//                   (an impact, a blocked joint) loads the spring;
// (tests/worker/robot/supervisor_test.cc prints how close walking from standing comes to each.)
//   watchdog        a fresh state at least every watchdog_s (robot time).
struct SafetyLimits {
  double joint_margin_rad = 0.10;
  double current_factor = 1.25;  // measured |I| above this times I(torque_limit): stop
  double max_pitch_rad = 1.2;    // |main body pitch| above this: stop (the fall rule is 0.9)
  double watchdog_s = 0.010;     // no fresh state for this long (robot time): stop
  double min_height_fraction = 0.4;
  double height_margin_m = 0.05;
  double joint_rate_factor = 2.0;
  double deflection_factor = 1.0;
};

// The numbers SafetyLimits come to on a model, per actuator [leg0 hip, leg0 knee, leg1 hip,
// leg1 knee] where they differ.
struct SafetyBounds {
  std::array<double, 4> joint_lo{}, joint_hi{};  // rad
  std::array<double, 4> max_torque{};            // N m, the motor's torque limit (commands clip)
  std::array<double, 4> max_joint_rate{};        // rad/s
  std::array<double, 4> max_deflection{};        // rad
  double min_height = 0.0, max_height = 0.0;     // m, planarizer y
};
// Throws std::invalid_argument naming the field for limits that are not finite and > 0
// (joint_margin_rad and height_margin_m may be 0; min_height_fraction must be < 1).
SafetyBounds BoundsFor(const sim::ModelParams& model, const SafetyLimits& limits);

enum class SafetyEventKind : std::uint8_t {
  kWatchdog,
  kJointLimit,
  kCurrentLimit,
  kPitchLimit,
  kEmergencyStop,
  kRobotFault,
  kLinkError,
  kCommandClipped,  // a command above the current limit was clipped (logged, not a stop)
  kHeightLimit,
  kJointRateLimit,
  kDeflectionLimit,
};
const char* SafetyEventName(SafetyEventKind kind);

struct SafetyEvent {
  double time_s = 0.0;  // robot time of the last good reading
  double wall_s = 0.0;  // wall time since Enable
  SafetyEventKind kind = SafetyEventKind::kWatchdog;
  int actuator = -1;   // the joint or motor concerned, -1 for none
  double value = 0.0;  // the reading that broke the limit
};

// The safety supervisor between the controller and the robot (a RobotInterface around
// another). Every Read checks, in this order: the emergency-stop flag (set by a signal
// handler or a key, any thread), the inner Read's status (kTimeout: the watchdog), the joint
// angles against the model's ranges +- margin, the joint rates, the springs' deflections, the
// measured currents, the pitch, the body height (SafetyLimits; a NaN breaks every one). Any of them
// stops the motors at once (a zero command, then Disable, in the same call), records the
// event and makes this and every later Read and Write of the trial fail (kFault, or kTimeout
// for the watchdog) until the next Enable, so the episode is aborted. Commands above the
// current limit are clipped to it and recorded (kCommandClipped, once per trial per motor).
class SafetySupervisor : public control::RobotInterface {
 public:
  SafetySupervisor(control::RobotInterface* inner, const sim::ModelParams& model,
                   const SafetyLimits& limits, const std::atomic<bool>* estop,
                   const std::array<double, 4>& torque_constant);

  control::Status Init() override { return inner_->Init(); }
  control::Status Enable() override;
  control::Status Read(control::Sensors* sensors) override;
  control::Status Write(const control::Commands& commands) override;
  control::Status Disable() override { return inner_->Disable(); }
  double period() const override { return inner_->period(); }
  bool free_running() const override { return inner_->free_running(); }

  bool stopped() const { return stopped_; }
  const std::vector<SafetyEvent>& events() const { return events_; }
  // The commands last sent to the robot (after clipping; zero after a stop).
  const control::Commands& last_sent() const { return last_sent_; }
  // Wall time from Enable to the stop, s (-1 while not stopped).
  double stop_wall_s() const { return stop_wall_s_; }
  const SafetyBounds& bounds() const { return bounds_; }

 private:
  control::Status Stop(SafetyEventKind kind, int actuator, double value,
                       const control::Status& status);
  double WallSinceEnable() const;

  control::RobotInterface* inner_;
  SafetyLimits limits_;
  const std::atomic<bool>* estop_;
  SafetyBounds bounds_;
  std::array<double, 4> max_current_{};
  std::array<double, 4> torque_constant_{};
  bool stopped_ = false;
  control::Status stop_status_;
  std::vector<SafetyEvent> events_;
  std::array<bool, 4> clipped_{};
  control::Commands last_sent_;
  double last_time_ = 0.0;
  std::int64_t enable_ns_ = 0;
  double stop_wall_s_ = -1.0;
};

}  // namespace ramone::robot

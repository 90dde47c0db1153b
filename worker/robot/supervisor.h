#pragma once

#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include "control/robot_interface.h"
#include "sim/model_params.h"

namespace ramone::robot {

// Limits the supervisor enforces. Defaults from the model: joint ranges widened by
// joint_margin_rad, currents at current_factor times the current of the motor's torque limit.
struct SafetyLimits {
  double joint_margin_rad = 0.10;
  double current_factor = 1.25;  // measured |I| above this times I(torque_limit): stop
  double max_pitch_rad = 1.2;    // |main body pitch| above this: stop (the fall rule is 0.9)
  double watchdog_s = 0.010;     // no fresh state for this long (robot time): stop
};

enum class SafetyEventKind : std::uint8_t {
  kWatchdog,
  kJointLimit,
  kCurrentLimit,
  kPitchLimit,
  kEmergencyStop,
  kRobotFault,
  kLinkError,
  kCommandClipped,  // a command above the current limit was clipped (logged, not a stop)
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
// angles against the model's ranges +- margin, the measured currents, the pitch. Any of them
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

 private:
  control::Status Stop(SafetyEventKind kind, int actuator, double value,
                       const control::Status& status);
  double WallSinceEnable() const;

  control::RobotInterface* inner_;
  SafetyLimits limits_;
  const std::atomic<bool>* estop_;
  std::array<double, 4> lo_{}, hi_{};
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

#pragma once

#include <functional>
#include <vector>

#include "control/robot_interface.h"

namespace ramone::control {

// A robot without physics, for tests of everything above the interface. Read returns
// `state`; Write records the commands, copies them into the state as currents
// (current = torque / torque_constant), advances state.time by one period and then calls
// `on_write` (when set) so that a test can move the state along. Calls out of the life cycle's
// order return kNotReady, as the interface says.
//
// Fault injection: the `fail_read_at`-th Read and the `fail_write_at`-th Write (1-based,
// counted since construction; 0 = never) and every one after it return `fail_status`.
class MockRobot : public RobotInterface {
 public:
  explicit MockRobot(double period = 0.001, double torque_constant = 1.0);

  Status Init() override;
  Status Enable() override;
  Status Read(Sensors* sensors) override;
  Status Write(const Commands& commands) override;
  Status Disable() override;
  double period() const override { return period_; }

  Sensors state;
  std::function<void(MockRobot*)> on_write;
  long fail_read_at = 0;
  long fail_write_at = 0;
  Status fail_status{StatusCode::kTimeout, "MockRobot: injected failure"};

  const std::vector<Commands>& written() const { return written_; }
  bool initialised() const { return initialised_; }
  bool enabled() const { return enabled_; }
  long reads() const { return reads_; }
  long writes() const { return writes_; }
  long enables() const { return enables_; }
  long disables() const { return disables_; }

 private:
  double period_;
  double torque_constant_;
  bool initialised_ = false;
  bool enabled_ = false;
  long reads_ = 0, writes_ = 0, enables_ = 0, disables_ = 0;
  std::vector<Commands> written_;
};

}  // namespace ramone::control

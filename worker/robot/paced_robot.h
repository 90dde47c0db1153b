#pragma once

#include <cstdint>
#include <limits>
#include <vector>

#include "control/robot_interface.h"

namespace ramone::robot {

// Cycle timing of a real-time loop: how late each cycle started against its deadline.
struct CycleTiming {
  std::vector<double> start_error_s;  // one per cycle, >= 0 (reserved up front)
  std::uint64_t overruns = 0;         // cycles that started a whole period or more late
  double Median() const;
  double Percentile(double p) const;  // p in [0, 100]
  double Max() const;
};

// Paces a robot's control loop at absolute deadlines: each Read first sleeps until the
// cycle's deadline (clock_nanosleep, CLOCK_MONOTONIC, TIMER_ABSTIME), then reads the inner
// robot. The first Read after Enable starts the clock half a wall period after it is called
// (mid-way between two of the robot's states, as Enable returns on one); deadline k is
// start + k * wall_period, wall_period = inner->period() / time_scale. A cycle that starts a whole
// period or more late is an overrun: the deadlines then restart from now instead of bursting to
// catch up. Everything else passes through.
class PacedRobot : public control::RobotInterface {
 public:
  // max_cycles: capacity reserved for the timing record (no allocation in the loop).
  PacedRobot(control::RobotInterface* inner, double time_scale, std::size_t max_cycles);

  control::Status Init() override { return inner_->Init(); }
  control::Status Enable() override;
  control::Status Read(control::Sensors* sensors) override;
  control::Status Write(const control::Commands& commands) override {
    return inner_->Write(commands);
  }
  control::Status Disable() override { return inner_->Disable(); }
  double period() const override { return inner_->period(); }
  bool free_running() const override { return inner_->free_running(); }

  const CycleTiming& timing() const { return timing_; }
  // How late the last Read's cycle started, s; NaN for the first cycle after Enable (its
  // deadline starts the clock) and before any Read.
  double last_start_error_s() const { return last_start_error_s_; }
  std::int64_t wall_period_ns() const { return wall_period_ns_; }

 private:
  control::RobotInterface* inner_;
  double time_scale_;
  std::size_t max_cycles_;
  std::int64_t wall_period_ns_ = 0;
  std::int64_t deadline_ns_ = 0;
  bool started_ = false;
  double last_start_error_s_ = std::numeric_limits<double>::quiet_NaN();
  CycleTiming timing_;
};

}  // namespace ramone::robot

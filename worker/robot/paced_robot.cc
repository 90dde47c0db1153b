#include "worker/robot/paced_robot.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "worker/robot/clock.h"

namespace ramone::robot {

double CycleTiming::Percentile(double p) const {
  if (start_error_s.empty()) return 0.0;
  std::vector<double> v = start_error_s;
  std::sort(v.begin(), v.end());
  const double rank = p / 100.0 * static_cast<double>(v.size() - 1);
  return v[static_cast<std::size_t>(std::lround(rank))];
}

double CycleTiming::Median() const { return Percentile(50.0); }

double CycleTiming::Max() const {
  return start_error_s.empty() ? 0.0
                               : *std::max_element(start_error_s.begin(), start_error_s.end());
}

PacedRobot::PacedRobot(control::RobotInterface* inner, double time_scale, std::size_t max_cycles)
    : inner_(inner), time_scale_(time_scale), max_cycles_(max_cycles) {
  timing_.start_error_s.reserve(max_cycles);
}

control::Status PacedRobot::Enable() {
  const control::Status s = inner_->Enable();
  wall_period_ns_ = static_cast<std::int64_t>(std::llround(inner_->period() / time_scale_ * 1e9));
  started_ = false;
  last_start_error_s_ = std::numeric_limits<double>::quiet_NaN();
  timing_.start_error_s.clear();
  timing_.overruns = 0;
  return s;
}

control::Status PacedRobot::Read(control::Sensors* sensors) {
  if (!started_) {
    // Enable returns just after the robot's first enabled state arrived: half a period later
    // is the middle of the robot's period, farthest from its next state and next tick.
    started_ = true;
    deadline_ns_ = MonotonicNs() + wall_period_ns_ / 2;
    SleepUntilNs(deadline_ns_);
  } else {
    deadline_ns_ += wall_period_ns_;
    SleepUntilNs(deadline_ns_);
    const std::int64_t now = MonotonicNs();
    const std::int64_t late = now - deadline_ns_;
    last_start_error_s_ = static_cast<double>(late) * 1e-9;
    if (timing_.start_error_s.size() < max_cycles_) {
      timing_.start_error_s.push_back(static_cast<double>(late) * 1e-9);
    }
    if (late >= wall_period_ns_) {
      ++timing_.overruns;
      deadline_ns_ = now;
    }
  }
  return inner_->Read(sensors);
}

}  // namespace ramone::robot

#pragma once

#include <cstddef>
#include <deque>

namespace ramone::robot {

// A cap on trials per hour: at most max_per_hour trial starts in any 3600 s window.
// Times are seconds on any monotonic clock.
class TrialLimiter {
 public:
  // Throws std::invalid_argument for max_per_hour < 1.
  explicit TrialLimiter(int max_per_hour);
  // Seconds to wait from `now` before the next trial may start (0 when it may start now).
  double WaitBefore(double now) const;
  // Records a trial started at `now` (call only when WaitBefore(now) == 0).
  void Start(double now);
  std::size_t in_window(double now) const;

 private:
  int max_;
  std::deque<double> starts_;
};

}  // namespace ramone::robot

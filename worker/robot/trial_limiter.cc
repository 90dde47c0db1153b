#include "worker/robot/trial_limiter.h"

#include <stdexcept>

namespace ramone::robot {

constexpr double kHour = 3600.0;

TrialLimiter::TrialLimiter(int max_per_hour) : max_(max_per_hour) {
  if (max_per_hour < 1) throw std::invalid_argument("max trials per hour must be >= 1");
}

std::size_t TrialLimiter::in_window(double now) const {
  std::size_t n = 0;
  for (double t : starts_) n += now - t < kHour ? 1 : 0;
  return n;
}

double TrialLimiter::WaitBefore(double now) const {
  if (in_window(now) < static_cast<std::size_t>(max_)) return 0.0;
  // The window frees up when the oldest start inside it is an hour old.
  for (double t : starts_) {
    if (now - t < kHour) return t + kHour - now;
  }
  return 0.0;
}

void TrialLimiter::Start(double now) {
  while (!starts_.empty() && now - starts_.front() >= kHour) starts_.pop_front();
  starts_.push_back(now);
}

}  // namespace ramone::robot

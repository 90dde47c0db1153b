#include "control/episode_log.h"

#include <cstddef>

namespace ramone::control {
namespace {

constexpr int kRing = kSpeedWindowSteps + 1;

}  // namespace

void EpisodeLog::Start(double time, double body_x, int stance_leg) {
  *this = EpisodeLog{};
  start_time_ = end_time_ = last_touchdown_time_ = time;
  start_x_ = end_x_ = body_x;
  stance_leg_ = stance_leg;
}

void EpisodeLog::Touchdown(double time, double body_x, int leg) {
  if (leg == stance_leg_) alternating_ = false;
  stance_leg_ = leg;
  ring_[static_cast<std::size_t>(steps_ % kRing)] = {time, body_x};
  ++steps_;
  last_touchdown_time_ = time;
}

void EpisodeLog::Fall(double time, FallReason reason) {
  if (fell()) return;
  reason_ = reason;
  fall_time_ = time;
}

void EpisodeLog::End(double time, double body_x, double energy_j) {
  end_time_ = time;
  end_x_ = body_x;
  energy_j_ = energy_j;
}

double EpisodeLog::window_start_time() const {
  if (steps_ <= kSpeedWindowSteps) return start_time_;
  // Touchdown number steps_ - 6 (1-based) began the sixth-last step.
  return ring_[static_cast<std::size_t>((steps_ - kSpeedWindowSteps - 1) % kRing)].time;
}

double EpisodeLog::window_start_x() const {
  if (steps_ <= kSpeedWindowSteps) return start_x_;
  return ring_[static_cast<std::size_t>((steps_ - kSpeedWindowSteps - 1) % kRing)].x;
}

}  // namespace ramone::control

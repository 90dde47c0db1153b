#include "control/cost.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace ramone::control {
namespace {

constexpr int kRing = kSpeedWindowSteps + 1;

double Positive(bool has, double value, double fallback, const char* field) {
  if (!has) return fallback;
  if (!std::isfinite(value) || value <= 0.0) {
    throw std::invalid_argument(std::string("EpisodeConfig.") + field +
                                " must be finite and > 0, got " + std::to_string(value));
  }
  return value;
}

}  // namespace

EpisodeParams ResolveEpisodeParams(const pb::EpisodeConfig& c) {
  EpisodeParams p;
  p.duration_s = Positive(c.has_duration_s(), c.duration_s(), p.duration_s, "duration_s");
  p.stall_time_s = Positive(c.has_stall_time_s(), c.stall_time_s(), p.stall_time_s, "stall_time_s");
  p.min_distance_m =
      Positive(c.has_min_distance_m(), c.min_distance_m(), p.min_distance_m, "min_distance_m");
  p.speed_tolerance =
      Positive(c.has_speed_tolerance(), c.speed_tolerance(), p.speed_tolerance, "speed_tolerance");
  p.min_hip_height_m = Positive(c.has_min_hip_height_m(), c.min_hip_height_m(), p.min_hip_height_m,
                                "min_hip_height_m");
  p.max_pitch_rad =
      Positive(c.has_max_pitch_rad(), c.max_pitch_rad(), p.max_pitch_rad, "max_pitch_rad");
  p.control_period_s = Positive(c.has_control_period_s(), c.control_period_s(), p.control_period_s,
                                "control_period_s");
  if (c.has_start_push()) {
    if (!std::isfinite(c.start_push()) || c.start_push() < 0.0 || c.start_push() > 5.0) {
      throw std::invalid_argument("EpisodeConfig.start_push must be within [0, 5] rad, got " +
                                  std::to_string(c.start_push()));
    }
    p.start_push = c.start_push();
  }
  if (c.has_start_push_phase()) {
    if (!std::isfinite(c.start_push_phase()) || c.start_push_phase() <= 0.0 ||
        c.start_push_phase() > 1.0) {
      throw std::invalid_argument("EpisodeConfig.start_push_phase must be within (0, 1], got " +
                                  std::to_string(c.start_push_phase()));
    }
    p.start_push_phase = c.start_push_phase();
  }
  if (c.has_start_push_max_speed()) {
    if (!std::isfinite(c.start_push_max_speed()) || c.start_push_max_speed() < 0.0 ||
        c.start_push_max_speed() > 2.0) {
      throw std::invalid_argument(
          "EpisodeConfig.start_push_max_speed must be within [0, 2] m/s, got " +
          std::to_string(c.start_push_max_speed()));
    }
    p.start_push_max_speed = c.start_push_max_speed();
  }
  if (c.has_start()) {
    p.start = c.start() == pb::START_STANDING ? EpisodeStart::kStanding : EpisodeStart::kOrbit;
  }
  if (c.has_min_steps()) {
    if (c.min_steps() < 1) {
      throw std::invalid_argument("EpisodeConfig.min_steps must be >= 1, got " +
                                  std::to_string(c.min_steps()));
    }
    p.min_steps = c.min_steps();
  }
  return p;
}

std::string_view FallReasonName(FallReason reason) {
  switch (reason) {
    case FallReason::kNone:
      return "";
    case FallReason::kLowBody:
      return "main body too low";
    case FallReason::kPitch:
      return "main body pitched too far";
    case FallReason::kIllegalContact:
      return "illegal ground contact";
    case FallReason::kNonFinite:
      return "non-finite state";
    case FallReason::kStall:
      return "stall: no touchdown";
  }
  return "unknown";
}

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

pb::EpisodeResult Score(const EpisodeLog& log, const EpisodeParams& params, double desired_speed,
                        double mass_kg, double gravity) {
  pb::EpisodeResult r;
  const double distance = log.end_x() - log.start_x();
  const double cot =
      log.energy_j() / (mass_kg * gravity * std::max(distance, params.min_distance_m));
  const double window = log.end_time() - log.window_start_time();
  const double mean_speed = window > 0.0 ? (log.end_x() - log.window_start_x()) / window : 0.0;
  const double error = mean_speed - desired_speed;
  r.set_fell(log.fell());
  r.set_fall_time(log.fell() ? log.fall_time() : log.end_time());
  r.set_sim_time(log.end_time() - log.start_time());
  r.set_cot(cot);
  r.set_mean_speed(mean_speed);
  r.set_speed_error(error);
  r.set_steps(log.steps());
  r.set_energy_j(log.energy_j());
  r.set_distance_m(distance);
  r.set_fall_reason(std::string(FallReasonName(log.reason())));
  if (log.fell()) {
    r.set_cost(kFallBase +
               kFallPerSecond * (params.duration_s - (log.fall_time() - log.start_time())));
  } else {
    r.set_cost(kCotWeight * cot + kSpeedWeight * error * error);
  }
  r.set_walking(!log.fell() && log.steps() >= params.min_steps && log.alternating() &&
                std::abs(error) <= params.speed_tolerance * desired_speed);
  return r;
}

}  // namespace ramone::control

#include "control/score.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace ramone::control {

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

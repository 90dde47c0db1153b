#include "worker/sim_backend.h"

#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <stdexcept>
#include <string>

#include "control/cost.h"
#include "control/episode.h"
#include "control/hzd_controller.h"

namespace ramone::worker {

SimBackend::SimBackend(const sim::ModelParams& model,
                       std::shared_ptr<const control::GaitLibrary> gaits)
    : sim_(model), gaits_(std::move(gaits)) {
  if (!gaits_) throw std::invalid_argument("SimBackend: no gait library");
}

pb::Result SimBackend::Evaluate(const pb::Task& task) {
  const auto start = std::chrono::steady_clock::now();
  pb::Result result = UnscoredResult(task);
  try {
    if (task.objective() != pb::OBJECTIVE_EPISODE) {
      throw std::invalid_argument("task.objective " + pb::Objective_Name(task.objective()) +
                                  " is not OBJECTIVE_EPISODE");
    }
    if (task.x_size() != 4) throw std::invalid_argument("task.x must hold the four gains");
    const control::Gains gains{task.x(0), task.x(1), task.x(2), task.x(3)};
    control::ValidateGains(gains);
    if (!std::isfinite(task.speed()) || !(task.speed() > 0)) {
      throw std::invalid_argument("task.speed must be finite and > 0");
    }
    const control::EpisodeParams params = control::ResolveEpisodeParams(task.episode());
    const control::Gait& gait = gaits_->ForSpeed(task.speed());
    if (task.has_scenario()) {
      // A perturbed copy of the model in its own world, and the episode's disturbances.
      const sim::ModelParams model = control::ModelForScenario(sim_.params(), task.scenario());
      const control::Disturbance d = control::DisturbanceFromScenario(task.scenario());
      sim::Simulation scenario_sim(model);
      *result.mutable_episode() =
          control::RunEpisode(&scenario_sim, gait, gains, task.speed(), params, d);
    } else {
      *result.mutable_episode() = control::RunEpisode(&sim_, gait, gains, task.speed(), params);
    }
    result.set_cost(result.episode().cost());
  } catch (const std::exception& e) {
    result.clear_episode();
    result.set_cost(std::numeric_limits<double>::infinity());
    result.set_error(e.what());
  }
  result.set_wall_time(
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  return result;
}

}  // namespace ramone::worker

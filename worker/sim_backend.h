#pragma once

#include <memory>

#include "control/gait_library.h"
#include "proto/ramone.pb.h"
#include "sim/model_params.h"
#include "sim/simulation.h"
#include "worker/backend.h"

namespace ramone::worker {

// Scores an OBJECTIVE_EPISODE task by running one episode of the simulated robot
// (control::RunEpisode): task.x = gains k_fc, k_fp, k_hip, k_knee, task.speed the desired speed
// (m/s), task.episode the episode settings, the reference gait the library's nearest to the
// speed. The backend owns one Simulation (one ODE world) built at construction and reused for
// every nominal episode; use one instance per thread. A task with a scenario (robust
// evaluation) runs in a world built for it from control::ModelForScenario(model, scenario),
// under control::DisturbanceFromScenario(scenario); a bad scenario is an error result.
//
// Result: cost = episode.cost, episode filled, wall_time. A fall is a result. A task it cannot
// run (another objective, not four gains, a negative or non-finite gain, a speed that is not
// finite and > 0, bad episode settings) returns error set and cost +inf; Evaluate never throws.
class SimBackend final : public Backend {
 public:
  // Throws std::invalid_argument for bad model params.
  SimBackend(const sim::ModelParams& model, std::shared_ptr<const control::GaitLibrary> gaits);

  pb::BackendKind kind() const override { return pb::BACKEND_SIM; }
  pb::Result Evaluate(const pb::Task& task) override;

 private:
  sim::Simulation sim_;
  std::shared_ptr<const control::GaitLibrary> gaits_;
};

}  // namespace ramone::worker

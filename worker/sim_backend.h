#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "control/gait_library.h"
#include "proto/ramone.pb.h"
#include "sim/model_params.h"
#include "sim/simulation.h"
#include "worker/backend.h"

namespace ramone::worker {

// Scores an OBJECTIVE_EPISODE task by running one episode of the simulated robot
// (control::RunEpisode): task.x = gains k_fc, k_fp, k_hip, k_knee, task.speed the desired speed
// (m/s), task.episode the episode settings, task.model the model (the job's resolved
// JobConfig.model; unset fields take sim::ModelParams' defaults), the reference gait the
// library's nearest to the speed. A task without a model is refused: a worker never runs a model
// of its own choosing; nor a task naming another gait library (task.gait_library, the hash of
// control::GaitLibraryHash) than its own.
//
// The backend keeps one built Simulation (one ODE world) per distinct resolved model, reused for
// every episode on that model, at most `max_models` of them (the least recently used is dropped
// beyond that). Use one instance per thread. A task with a scenario (robust evaluation) runs in
// a world built for it from control::ModelForScenario(task's model, scenario), under
// control::DisturbanceFromScenario(scenario); a bad scenario is an error result.
//
// An OBJECTIVE_GAIT_DESIGN task scores a designed gait instead (control/design_objective.h):
// task.x = a pb::GaitDesign in the unit box of control::DesignBoxFor(task.speed), built by
// control::DesignGait on the task's model and run with task.gait_design's gains; cost = the
// design score, clearance_m set. A design that cannot be built is a result too: cost 1e6,
// `infeasible` saying why, no episode. The library serves only the standing episode of
// gait_design.from_standing (the candidate in place of its gait at the speed); a task naming
// another library is refused here too.
//
// Result: cost = episode.cost, episode filled, wall_time. A fall is a result. A task it cannot
// run (another objective, no model or a bad one, not four gains, a negative or non-finite gain,
// a speed that is not finite and > 0, bad episode settings) returns error set and cost +inf;
// Evaluate never throws.
class SimBackend final : public Backend {
 public:
  explicit SimBackend(std::shared_ptr<const control::GaitLibrary> gaits,
                      std::size_t max_models = 8);

  pb::BackendKind kind() const override { return pb::BACKEND_SIM; }
  pb::Result Evaluate(const pb::Task& task) override;

  // Simulations built so far (a rebuild after eviction counts again), and those held now.
  long builds() const { return builds_; }
  std::size_t models() const { return sims_.size(); }

 private:
  // The Simulation of a model, built on first use. Throws std::invalid_argument for bad params.
  sim::Simulation* SimulationFor(const pb::ModelParams& model);

  struct Entry {
    std::string key;  // the resolved model, serialised deterministically
    std::unique_ptr<sim::Simulation> sim;
    std::uint64_t last_use = 0;
  };
  std::shared_ptr<const control::GaitLibrary> gaits_;
  std::size_t max_models_;
  std::vector<Entry> sims_;
  std::uint64_t uses_ = 0;
  long builds_ = 0;
};

}  // namespace ramone::worker

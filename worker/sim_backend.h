#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "control/episode_params.h"
#include "control/gains.h"
#include "control/gait_library.h"
#include "proto/model.pb.h"
#include "proto/scenario.pb.h"
#include "proto/task.pb.h"
#include "sim/model_params.h"
#include "sim/simulation.h"
#include "worker/backend.h"
#include "worker/task_check.h"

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
// beyond that). Use one instance per thread. A task with a scenario (robust evaluation) runs on
// the model control::ModelForScenario(task's model, scenario), under
// control::DisturbanceFromScenario(scenario); a bad scenario is an error result. Its world is
// kept the same way, keyed by that perturbed model, at most `max_scenario_models` of them: every
// candidate of a generation runs the generation's same scenarios, so a worker builds each
// scenario's world once instead of once per task. A reused world gives the episode a fresh one
// gives, bit for bit (Simulation::Reset places the whole state; tests compare them).
//
// An OBJECTIVE_GAIT_DESIGN task scores a designed gait instead (control/design_objective.h):
// task.x = a pb::GaitDesign in the unit box of control::DesignBoxFor(task.speed), built by
// control::DesignGait on the task's model and run with task.gait_design's gains; cost = the
// design score, clearance_m set. A design that cannot be built is a result too: cost 1e6,
// `infeasible` saying why, no episode. The library serves only the standing episode of
// gait_design.from_standing (the candidate in place of its gait at the speed); a task naming
// another library is refused here too.
//
// A library in the task (task.library, JobConfig.gait_library_file) replaces the built-in one
// for that task once its hash equals task.gait_library (the last one is kept built).
//
// A co-design task (task.codesign, control/codesign.h) carries x = the four gains and one scale
// per named design parameter: its gait is control::CodesignGait of the library gait's design at
// the speed, scaled, built on the task's nominal model (its orbit found with task.design_gains
// when set, else x's gains) and run with x's gains under the task's scenario; from
// standing, the library with that gait in place of its gait at the speed (control::WithGait).
// The last 16 such gaits are kept, so a candidate's scenario tasks build its gait once. A design
// that cannot be built is a result as for gait design (cost 1e6, `infeasible`).
//
// Result: cost = episode.cost, episode filled, wall_time. A fall is a result. A task it cannot
// run (worker/task_check.h's CheckTask: another objective, a number outside the range table, not
// four gains, a gain outside its range, bad episode settings; then no model or a bad one, another
// gait library) returns error set and cost +inf; Evaluate never throws.
class SimBackend final : public Backend {
 public:
  // max_scenario_models: the scenario worlds kept (about 20 kB each); the default holds all of a
  // generation's scenarios (RobustnessConfig.scenarios is at most 256) or of a validation set of
  // up to 256.
  explicit SimBackend(std::shared_ptr<const control::GaitLibrary> gaits, std::size_t max_models = 8,
                      std::size_t max_scenario_models = 256);

  pb::BackendKind kind() const override { return pb::BACKEND_SIM; }
  pb::Result Evaluate(const pb::Task& task) override;

  // Simulations built so far, scenarios' included (a rebuild after eviction counts again), and
  // those held now of task models and of scenarios' perturbed models.
  long builds() const { return builds_; }
  std::size_t models() const { return sims_.size(); }
  std::size_t scenario_models() const { return scenario_sims_.size(); }

 private:
  struct Entry {
    std::string key;  // the resolved model, serialised deterministically
    std::unique_ptr<sim::Simulation> sim;
    std::uint64_t last_use = 0;
  };
  // The Simulation of `params` in `cache`, built on first use; beyond `capacity` the least
  // recently used one is dropped. Throws std::invalid_argument for bad params.
  sim::Simulation* Cached(std::vector<Entry>* cache, std::size_t capacity,
                          const sim::ModelParams& params);
  // The Simulation of a task's model. Throws std::invalid_argument for bad params.
  sim::Simulation* SimulationFor(const pb::ModelParams& model);
  // The Simulation of a scenario's perturbed copy of `nominal` (control::ModelForScenario;
  // throws std::invalid_argument for a bad scenario). Never drops a task model's Simulation.
  sim::Simulation* ScenarioSimulationFor(const sim::ModelParams& nominal,
                                         const pb::Scenario& scenario);
  // The task's library (task.library, checked against task.gait_library) or the built-in one.
  const control::GaitLibrary& LibraryFor(const pb::Task& task);
  struct CodesignEntry {
    std::string key;  // what the gait is a function of, serialised deterministically
    control::Gains gains;
    control::Gait gait;
    std::string infeasible;                           // non-empty: the design cannot be built (why)
    std::unique_ptr<control::GaitLibrary> with_gait;  // the library with the gait (standing)
    std::uint64_t last_use = 0;
  };
  // The co-design gait of a task, built on `nominal` on first use.
  CodesignEntry& CodesignFor(const pb::Task& task, const control::GaitLibrary& library,
                             sim::Simulation* nominal, const CheckedTask& checked);

  std::shared_ptr<const control::GaitLibrary> gaits_;
  std::size_t max_models_;
  std::size_t max_scenario_models_;
  std::vector<Entry> sims_;
  std::vector<Entry> scenario_sims_;
  std::shared_ptr<const control::GaitLibrary> task_library_;
  std::vector<CodesignEntry> codesign_;
  std::uint64_t uses_ = 0;
  long builds_ = 0;
};

}  // namespace ramone::worker

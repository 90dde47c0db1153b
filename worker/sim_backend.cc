#include "worker/sim_backend.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <span>
#include <stdexcept>
#include <string>

#include "control/codesign.h"
#include "control/design_objective.h"
#include "control/episode.h"
#include "control/episode_params.h"
#include "control/gains.h"
#include "control/gait_design.h"
#include "control/hzd_controller.h"
#include "proto/deterministic_bytes.h"
#include "worker/task_check.h"

namespace ramone::worker {

SimBackend::SimBackend(std::shared_ptr<const control::GaitLibrary> gaits, std::size_t max_models,
                       std::size_t max_scenario_models)
    : gaits_(std::move(gaits)),
      max_models_(std::max<std::size_t>(1, max_models)),
      max_scenario_models_(std::max<std::size_t>(1, max_scenario_models)) {
  if (!gaits_) throw std::invalid_argument("SimBackend: no gait library");
}

sim::Simulation* SimBackend::Cached(std::vector<Entry>* cache, std::size_t capacity,
                                    const sim::ModelParams& params) {
  const std::string key = wire::DeterministicBytes(sim::ToProto(params));
  ++uses_;
  for (Entry& e : *cache) {
    if (e.key == key) {
      e.last_use = uses_;
      return e.sim.get();
    }
  }
  if (cache->size() >= capacity) {
    cache->erase(std::min_element(cache->begin(), cache->end(), [](const Entry& a, const Entry& b) {
      return a.last_use < b.last_use;
    }));
  }
  cache->push_back(Entry{key, std::make_unique<sim::Simulation>(params), uses_});
  ++builds_;
  return cache->back().sim.get();
}

sim::Simulation* SimBackend::SimulationFor(const pb::ModelParams& model) {
  return Cached(&sims_, max_models_, sim::FromProto(model));  // throws for a bad model
}

sim::Simulation* SimBackend::ScenarioSimulationFor(const sim::ModelParams& nominal,
                                                   const pb::Scenario& scenario) {
  return Cached(&scenario_sims_, max_scenario_models_,
                control::ModelForScenario(nominal, scenario));
}

namespace {

// The cost of a gait design that cannot be built (an unreachable step, a knee bent the wrong
// way): far above any episode's, so CMA-ES moves away from it.
constexpr double kInfeasibleDesignCost = 1e6;

// Co-design gaits kept per backend: a candidate's M scenario tasks share one gait.
constexpr std::size_t kCodesignGaits = 16;

}  // namespace

const control::GaitLibrary& SimBackend::LibraryFor(const pb::Task& task) {
  if (!task.has_library()) {
    if (!task.gait_library().empty() && task.gait_library() != gaits_->content_hash()) {
      throw std::invalid_argument("task.gait_library " + task.gait_library() +
                                  " is not this worker's gait library " + gaits_->content_hash() +
                                  " and the task carries no library");
    }
    return *gaits_;
  }
  const std::string hash = control::GaitLibraryHash(task.library());
  if (task.gait_library() != hash) {
    throw std::invalid_argument("task.library has hash " + hash + ", task.gait_library says " +
                                task.gait_library());
  }
  if (!task_library_ || task_library_->content_hash() != hash) {
    try {
      task_library_ = std::make_shared<const control::GaitLibrary>(task.library());
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string("task.library: ") + e.what());
    }
  }
  return *task_library_;
}

SimBackend::CodesignEntry& SimBackend::CodesignFor(const pb::Task& task,
                                                   const control::GaitLibrary& library,
                                                   sim::Simulation* nominal,
                                                   const CheckedTask& checked) {
  const control::EpisodeParams& params = checked.episode;
  // The key: everything the gait is a function of.
  pb::Task key;
  *key.mutable_model() = task.model();
  *key.mutable_x() = task.x();
  *key.mutable_design_gains() = task.design_gains();
  key.set_speed(task.speed());
  *key.mutable_codesign() = task.codesign();
  key.set_gait_library(library.content_hash());
  *key.mutable_episode() = control::ToTaskProto(control::OrbitParams(params));
  const std::string bytes = wire::DeterministicBytes(key);
  ++uses_;
  for (CodesignEntry& e : codesign_) {
    if (e.key == bytes) {
      e.last_use = uses_;
      return e;
    }
  }
  if (codesign_.size() >= kCodesignGaits) {
    codesign_.erase(std::min_element(
        codesign_.begin(), codesign_.end(),
        [](const CodesignEntry& a, const CodesignEntry& b) { return a.last_use < b.last_use; }));
  }
  CodesignEntry e;
  e.key = bytes;
  e.last_use = uses_;
  const std::size_t k = static_cast<std::size_t>(task.x_size()) - control::kGainCount;
  e.gains = checked.gains;
  const control::Gait& base = library.ForSpeed(task.speed());
  if (!base.proto.has_design()) {
    throw std::invalid_argument("the library's gait at " + std::to_string(base.speed) +
                                " m/s records no design to co-design from");
  }
  const pb::GaitDesign design = control::ScaledDesign(
      base.proto.design(), task.codesign(),
      std::span<const double>(task.x().data() + control::kGainCount, k), params.start_push);
  try {
    e.gait = control::GaitFromProto(
        control::CodesignGait(nominal, design, checked.design_gains, task.speed(), params));
  } catch (const std::invalid_argument& err) {
    e.infeasible = err.what();
  }
  codesign_.push_back(std::move(e));
  return codesign_.back();
}

pb::Result SimBackend::Evaluate(const pb::Task& task) {
  const auto start = std::chrono::steady_clock::now();
  pb::Result result = UnscoredResult(task);
  try {
    const CheckedTask checked = CheckTask(task, {.gait_design = true, .codesign = true});
    if (!task.has_model()) throw std::invalid_argument("task.model is not set");
    const control::GaitLibrary& library = LibraryFor(task);
    const bool design = task.objective() == pb::OBJECTIVE_GAIT_DESIGN;
    const bool codesign = task.has_codesign();
    control::DesignScoring scoring;
    if (design) {
      if (!task.has_gait_design()) throw std::invalid_argument("task.gait_design is not set");
      scoring = control::ScoringFromProto(task.gait_design());
    }
    const control::EpisodeParams& params = checked.episode;
    sim::Simulation* sim = nullptr;
    try {
      sim = SimulationFor(task.model());
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string("task.model: ") + e.what());
    }
    // The scenario's perturbed copy of the task's model (its world kept like the model's), and
    // the episode's disturbances (robust evaluation).
    sim::Simulation* nominal = sim;
    control::Disturbance disturbance;
    if (task.has_scenario()) {
      sim = ScenarioSimulationFor(nominal->params(), task.scenario());
      disturbance = control::DisturbanceFromScenario(task.scenario());
    }
    if (design) {
      control::Gait gait;
      try {
        const pb::GaitDesign d = control::DesignFromUnit(
            std::span<const double>(task.x().data(), task.x().size()), task.speed());
        gait = control::GaitFromProto(control::DesignGait(sim->params(), d, task.speed()));
      } catch (const std::invalid_argument& e) {
        result.set_infeasible(e.what());
        result.set_cost(kInfeasibleDesignCost);
      }
      if (result.infeasible().empty()) {
        const control::DesignScore s = control::ScoreGait(sim, gait, task.speed(), params,
                                                          disturbance, scoring, false, &library);
        *result.mutable_episode() = s.episode;
        result.set_clearance_m(s.clearance);
        result.set_cost(s.score);
      }
    } else if (codesign) {
      CodesignEntry& e = CodesignFor(task, library, nominal, checked);
      if (!e.infeasible.empty()) {
        result.set_infeasible(e.infeasible);
        result.set_cost(kInfeasibleDesignCost);
      } else if (params.start == pb::START_STANDING) {
        // From standing: the library's start-up with the candidate's gait at its speed.
        if (!e.with_gait) {
          e.with_gait = std::make_unique<control::GaitLibrary>(control::WithGait(library, e.gait));
        }
        *result.mutable_episode() =
            control::RunEpisode(sim, *e.with_gait, e.gains, task.speed(), params, disturbance);
        result.set_cost(result.episode().cost());
      } else {
        *result.mutable_episode() =
            control::RunEpisode(sim, e.gait, e.gains, task.speed(), params, disturbance);
        result.set_cost(result.episode().cost());
      }
    } else {
      *result.mutable_episode() =
          control::RunEpisode(sim, library, checked.gains, task.speed(), params, disturbance);
      result.set_cost(result.episode().cost());
    }
  } catch (const std::exception& e) {
    result.clear_episode();
    result.clear_infeasible();
    result.set_cost(std::numeric_limits<double>::infinity());
    result.set_error(e.what());
  }
  result.set_wall_time(
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  return result;
}

}  // namespace ramone::worker

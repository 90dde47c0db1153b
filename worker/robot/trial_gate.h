#pragma once

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "control/gait_library.h"
#include "proto/episode.pb.h"
#include "proto/scenario.pb.h"
#include "proto/task.pb.h"
#include "sim/model_params.h"
#include "worker/robot/trial_limits.h"
#include "worker/sim_backend.h"

namespace ramone::robot {

// What the robot worker's own run of a task's sim-gate came to.
struct GateVerdict {
  bool passed = false;
  std::string refusal;            // "" when passed, else why the trial is refused
  pb::SimGate gate;               // the worker's own gate: its settings, passed and evidence
  pb::EpisodeResult nominal;      // the nominal standing episode in simulation
  pb::ScenarioSummary scenarios;  // the held-out scenarios' episodes (none run: 0 of them)
  bool cached = false;            // the verdict of an earlier task with the same settings
  // The share of the gate's episodes that walked: of the scenarios when there are any, else
  // 1 or 0 for the nominal alone.
  double walking_share() const;
};

// The robot worker does not trust the sim-gate a task carries (without DDS Security any
// participant on the domain can write one): before a trial it runs the gate itself, on its own
// sim backend (worker/sim_backend.h), with its own model and gait library, and refuses the
// trial unless the gate passes. The gate is the coordinator's (control/sim_gate.h, the code the
// coordinator's robot stage runs too): the nominal episode and the held-out scenarios
// control::SimGateScenarios draws from the gate's robustness settings and seed, judged by
// control::DecideSimGate (the nominal must walk, and at least min_walking of the scenarios).
//
// Check refuses, without simulating, a task whose gate record is not passed or is for other
// settings than the trial's: another speed, gains, start or episode (duration, fall, stall and
// walking rules, field by field), another gait library (content hash) or model than the
// worker's own (and a task.gait_library or task.model naming another), fewer scenarios or a
// lower walking share than the worker's limits require (TrialLimits::min_gate_scenarios,
// min_gate_walking), more than max_gate_scenarios, or robustness settings that are not
// resolved and valid (control::ResolveRobustness). The scenarios are run only when the
// nominal walks.
//
// Verdicts are cached per gate settings (speed, gains, episode, scenarios; the worker's model
// and library are fixed), at most max_cached of them (the oldest dropped beyond that): a task
// sent again is not simulated again. Not thread-safe (the robot backend has one slot).
class TrialGate {
 public:
  // Throws std::invalid_argument for no gait library or bad limits.
  TrialGate(const sim::ModelParams& model, std::shared_ptr<const control::GaitLibrary> gaits,
            const TrialLimits& limits, std::size_t max_cached = 256);

  GateVerdict Check(const pb::Task& task);

  long gates_simulated() const { return gates_simulated_; }  // cache misses that ran episodes
  long episodes() const { return episodes_; }                // simulated episodes, in total

 private:
  // "" when the gate record is for exactly the trial's settings and the worker's limits.
  std::string SettingsRefusal(const pb::Task& task) const;
  GateVerdict Run(const pb::Task& task, const pb::SimGate& settings);

  sim::ModelParams model_;
  std::string model_key_;  // the model, resolved and serialised deterministically
  std::shared_ptr<const control::GaitLibrary> gaits_;
  TrialLimits limits_;
  std::size_t max_cached_;
  worker::SimBackend sim_;
  struct Entry {
    std::string key;
    GateVerdict verdict;
  };
  std::vector<Entry> cache_;
  long gates_simulated_ = 0;
  long episodes_ = 0;
};

}  // namespace ramone::robot

#include "worker/robot/trial_gate.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <stdexcept>

#include "control/scenario.h"
#include "control/sim_gate.h"
#include "proto/deterministic_bytes.h"

namespace ramone::robot {
namespace {

std::string ModelKey(const pb::ModelParams& model) {
  return wire::DeterministicBytes(sim::ToProto(sim::FromProto(model)));
}

// The first field of the two episodes that differs ("" when none does), by reflection so that
// a field added to EpisodeConfig is compared too.
std::string FirstDifference(const pb::EpisodeConfig& a, const pb::EpisodeConfig& b) {
  const auto* d = a.GetDescriptor();
  const auto* r = a.GetReflection();
  for (int i = 0; i < d->field_count(); ++i) {
    const auto* f = d->field(i);
    pb::EpisodeConfig x = a, y = b;  // each reduced to field i alone
    for (int j = 0; j < d->field_count(); ++j) {
      if (j == i) continue;
      r->ClearField(&x, d->field(j));
      r->ClearField(&y, d->field(j));
    }
    if (wire::DeterministicBytes(x) != wire::DeterministicBytes(y)) return f->name();
  }
  if (wire::DeterministicBytes(a) != wire::DeterministicBytes(b)) return "(unknown fields)";
  return "";
}

}  // namespace

double GateVerdict::walking_share() const {
  if (scenarios.scenarios() > 0) {
    return static_cast<double>(scenarios.walking()) / scenarios.scenarios();
  }
  return nominal.walking() ? 1.0 : 0.0;
}

TrialGate::TrialGate(const sim::ModelParams& model,
                     std::shared_ptr<const control::GaitLibrary> gaits, const TrialLimits& limits,
                     std::size_t max_cached)
    : model_(model),
      model_key_(wire::DeterministicBytes(sim::ToProto(model))),
      gaits_(std::move(gaits)),
      limits_(limits),
      max_cached_(std::max<std::size_t>(1, max_cached)),
      sim_(gaits_, 2) {
  Validate(limits_);
}

std::string TrialGate::SettingsRefusal(const pb::Task& task) const {
  if (!task.has_sim_gate()) return "the task carries no sim-gate";
  const pb::SimGate& g = task.sim_gate();
  if (!g.passed()) return "the gains did not pass robust validation in simulation";
  if (g.speed() != task.speed()) return "the sim-gate is for another speed";
  if (g.gains_size() != task.x_size()) return "the sim-gate is for other gains";
  for (int i = 0; i < task.x_size(); ++i) {
    if (g.gains(i) != task.x(i)) return "the sim-gate is for other gains";
  }
  if (g.start() != task.episode().start() || g.episode().start() != task.episode().start()) {
    return "the sim-gate was not passed from the trial's start";
  }
  if (const std::string f = FirstDifference(g.episode(), task.episode()); !f.empty()) {
    return "the sim-gate is for another episode (episode." + f + " differs)";
  }
  if (g.gait_library() != gaits_->content_hash()) {
    return "the sim-gate is for another gait library (" + g.gait_library() + ", this worker's is " +
           gaits_->content_hash() + ")";
  }
  if (!task.gait_library().empty() && task.gait_library() != gaits_->content_hash()) {
    return "task.gait_library " + task.gait_library() + " is not this worker's gait library";
  }
  try {
    if (!g.has_model() || ModelKey(g.model()) != model_key_) {
      return "the sim-gate is for another model than this worker's";
    }
    if (task.has_model() && ModelKey(task.model()) != model_key_) {
      return "task.model is not this worker's model";
    }
  } catch (const std::invalid_argument& e) {
    return std::string("the sim-gate's model is not valid: ") + e.what();
  }
  if (g.scenarios() < limits_.min_gate_scenarios || g.scenarios() > limits_.max_gate_scenarios) {
    return "the sim-gate's " + std::to_string(g.scenarios()) +
           " held-out scenarios are outside this worker's [" +
           std::to_string(limits_.min_gate_scenarios) + ", " +
           std::to_string(limits_.max_gate_scenarios) + "] (--min-gate-scenarios)";
  }
  if (!(g.min_walking() >= limits_.min_gate_walking && g.min_walking() <= 1.0)) {
    return "the sim-gate's walking share " + std::to_string(g.min_walking()) +
           " is below this worker's " + std::to_string(limits_.min_gate_walking) +
           " (--gate-min-walking)";
  }
  if (g.scenarios() > 0) {
    try {
      const pb::RobustnessConfig r = control::ResolveRobustness(g.robustness());
      if (wire::DeterministicBytes(r) != wire::DeterministicBytes(g.robustness())) {
        return "the sim-gate's robustness settings are not resolved";
      }
    } catch (const std::invalid_argument& e) {
      return std::string("the sim-gate's robustness settings: ") + e.what();
    }
  }
  return "";
}

GateVerdict TrialGate::Check(const pb::Task& task) {
  GateVerdict v;
  v.refusal = SettingsRefusal(task);
  if (!v.refusal.empty()) return v;
  pb::SimGate settings = task.sim_gate();
  settings.clear_passed();
  settings.clear_evidence();
  const std::string key = wire::DeterministicBytes(settings);
  for (const Entry& e : cache_) {
    if (e.key == key) {
      GateVerdict cached = e.verdict;
      cached.cached = true;
      return cached;
    }
  }
  v = Run(task, settings);
  if (cache_.size() >= max_cached_) cache_.erase(cache_.begin());
  cache_.push_back({key, v});
  return v;
}

GateVerdict TrialGate::Run(const pb::Task& task, const pb::SimGate& settings) {
  GateVerdict v;
  ++gates_simulated_;
  // The gate's episodes exactly as the coordinator's sim workers run them, on this worker's
  // model and library.
  pb::Task t = task;
  t.clear_sim_gate();
  t.clear_scenario();
  *t.mutable_model() = sim::ToProto(model_);
  t.set_gait_library(gaits_->content_hash());
  const pb::Result nominal = sim_.Evaluate(t);
  ++episodes_;
  if (!nominal.error().empty()) {
    v.refusal = "the sim-gate's nominal episode cannot run: " + nominal.error();
    return v;
  }
  v.nominal = nominal.episode();
  std::vector<pb::Result> results;
  if (v.nominal.walking()) {
    for (const pb::Scenario& sc : control::SimGateScenarios(settings)) {
      *t.mutable_scenario() = sc;
      results.push_back(sim_.Evaluate(t));
      ++episodes_;
    }
  }
  v.scenarios = control::Summarize(results);
  v.gate = control::DecideSimGate(settings, v.nominal, v.scenarios);
  v.passed = v.gate.passed();
  if (!v.passed) {
    v.refusal = "the gains do not pass the sim-gate on this worker: " + v.gate.evidence() +
                (v.nominal.walking() ? "" : " (scenarios not run)");
  }
  spdlog::info("robot gate: task {} speed {:.3g}: {} ({} episodes simulated)", task.task_id(),
               task.speed(), v.passed ? "passed" : "not passed", 1 + results.size());
  return v;
}

}  // namespace ramone::robot

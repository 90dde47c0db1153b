#include "coordinator/results_writer.h"

#include <google/protobuf/descriptor.h>
#include <google/protobuf/util/json_util.h>
#include <google/protobuf/util/type_resolver.h>
#include <google/protobuf/util/type_resolver_util.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <memory>
#include <span>
#include <stdexcept>
#include <vector>

#include "control/gains.h"
#include "control/gait_design.h"
#include "proto/deterministic_bytes.h"
#include "proto/results.pb.h"
#include "spdlog/fmt/fmt.h"

namespace ramone::coordinator {
namespace {

namespace fs = std::filesystem;

// Round-trip formatting of doubles (17 significant digits).
std::string Num(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return fmt::format("{:.17g}", v);
}

constexpr const char* kTypeUrlPrefix = "type.googleapis.com";

// Sets a double field only when the value is finite (absent: no value).
template <typename Setter>
void SetFinite(double v, Setter set) {
  if (std::isfinite(v)) set(v);
}

// An episode's outcome (only the cost for an analytic result).
pb::EpisodeOutcome Outcome(const pb::Result& r) {
  pb::EpisodeOutcome o;
  SetFinite(r.cost(), [&](double v) { o.set_cost(v); });
  if (!r.has_episode()) return o;
  const pb::EpisodeResult& e = r.episode();
  SetFinite(e.cot(), [&](double v) { o.set_cot(v); });
  SetFinite(e.mean_speed(), [&](double v) { o.set_mean_speed(v); });
  SetFinite(e.speed_error(), [&](double v) { o.set_speed_error(v); });
  o.set_fell(e.fell());
  o.set_walking(e.walking());
  o.set_steps(e.steps());
  o.set_scuffs(e.scuffs());
  o.set_fall_reason(e.fall_reason());
  SetFinite(e.energy_j(), [&](double v) { o.set_energy_j(v); });
  SetFinite(e.distance_m(), [&](double v) { o.set_distance_m(v); });
  o.set_aborted(e.aborted());
  if (e.aborted()) o.set_abort_reason(e.abort_reason());
  return o;
}

pb::EpisodeOutcome Outcome(const pb::EpisodeResult& e) {
  pb::Result r;
  r.set_cost(e.cost());
  *r.mutable_episode() = e;
  return Outcome(r);
}

pb::SummaryResults Summary(const pb::ScenarioSummary& s) {
  pb::SummaryResults o;
  o.set_scenarios(s.scenarios());
  o.set_walking(s.walking());
  o.set_walking_fraction(s.walking() / static_cast<double>(std::max(1, s.scenarios())));
  o.set_falls(s.falls());
  o.set_errors(s.errors());
  SetFinite(s.cost_mean(), [&](double v) { o.set_cost_mean(v); });
  SetFinite(s.cot_mean(), [&](double v) { o.set_cot_mean(v); });
  SetFinite(s.cot_p90(), [&](double v) { o.set_cot_p90(v); });
  SetFinite(s.abs_speed_error_mean(), [&](double v) { o.set_abs_speed_error_mean(v); });
  SetFinite(s.abs_speed_error_p90(), [&](double v) { o.set_abs_speed_error_p90(v); });
  o.set_scuffs(s.scuffs());
  o.set_steps(s.steps());
  return o;
}

// The robust part of a stage's entry.
// The name of coordinate `i` of an episode job's point: a gain's, then a co-design parameter's.
std::string CoordinateName(const pb::JobConfig& c, int i) {
  if (i >= 0 && i < control::kGainCount) {
    return std::string(control::kGainFields[static_cast<std::size_t>(i)].name);
  }
  const int j = i - control::kGainCount;
  if (j >= 0 && j < c.codesign().parameters_size()) return c.codesign().parameters(j);
  return "?";
}

pb::RobustResults Robust(const pb::StageResult& d, const pb::JobConfig& c) {
  const pb::Validation& v = d.validation();
  pb::RobustResults o;
  o.set_best_generation(static_cast<std::int32_t>(d.best_generation()));
  *o.mutable_training() = Summary(d.best_training());
  if (d.has_initial_training()) *o.mutable_hand_training() = Summary(d.initial_training());
  o.set_validation_scenarios(v.scenarios());
  *o.mutable_validation() = Summary(v.best());
  *o.mutable_hand_validation() = Summary(v.hand());
  SetFinite(v.duration_s(), [&](double x) { o.set_nominal_duration_s(x); });
  *o.mutable_nominal() = Outcome(v.best_nominal());
  *o.mutable_hand_nominal() = Outcome(v.hand_nominal());
  for (const pb::SensitivityCase& sc : v.sensitivity()) {
    pb::SensitivityResults* s = o.add_sensitivity();
    s->set_gain(CoordinateName(c, sc.gain()));
    SetFinite(sc.scale(), [&](double x) { s->set_scale(x); });
    s->set_walking(sc.episode().walking());
    s->set_fell(sc.episode().fell());
    SetFinite(sc.episode().fall_time(), [&](double x) { s->set_fall_time(x); });
    SetFinite(sc.episode().cot(), [&](double x) { s->set_cot(x); });
  }
  if (v.has_best_standing()) *o.mutable_standing() = Outcome(v.best_standing());
  if (v.has_hand_standing()) *o.mutable_hand_standing() = Outcome(v.hand_standing());
  return o;
}

google::protobuf::Value Number(double v) {
  google::protobuf::Value n;
  if (std::isfinite(v)) {
    n.set_number_value(v);
  } else {
    n.set_null_value(google::protobuf::NULL_VALUE);
  }
  return n;
}

// The gains of a stage: by name for an episode job, a list otherwise.
google::protobuf::Value Gains(const pb::StageResult& d, bool episode, int design_scales) {
  google::protobuf::Value g;
  if (episode && d.best_x_size() == control::kGainCount + design_scales) {
    auto& fields = *g.mutable_struct_value()->mutable_fields();
    for (int j = 0; j < control::kGainCount; ++j)
      fields[std::string(control::kGainFields[static_cast<std::size_t>(j)].name)] =
          Number(d.best_x(j));
  } else {
    google::protobuf::ListValue* list = g.mutable_list_value();
    for (double v : d.best_x()) *list->add_values() = Number(v);
  }
  return g;
}

pb::SpeedResults Speed(const pb::StageResult& d, const pb::JobConfig& c) {
  const bool episode = c.objective() == pb::OBJECTIVE_EPISODE;
  const int k = c.codesign().parameters_size();
  pb::SpeedResults o;
  SetFinite(d.speed(), [&](double v) { o.set_speed(v); });
  *o.mutable_gains() = Gains(d, episode, k);
  if (episode && k > 0 && d.best_x_size() == control::kGainCount + k) {
    for (int j = 0; j < k; ++j) {
      (*o.mutable_design_scales())[c.codesign().parameters(j)] =
          d.best_x(control::kGainCount + j);
    }
  }
  // Robust stages: the figures of the nominal episode of the job's length (validation), the
  // cost the mean over the best's training scenarios.
  const bool robust = d.has_validation();
  pb::Result b = d.best();
  if (robust) *b.mutable_episode() = d.validation().best_episode();
  const pb::EpisodeOutcome best = Outcome(b);
  if (best.has_cost()) o.set_cost(best.cost());
  if (best.has_cot()) o.set_cot(best.cot());
  if (best.has_mean_speed()) o.set_mean_speed(best.mean_speed());
  if (best.has_speed_error()) o.set_speed_error(best.speed_error());
  if (best.has_fell()) o.set_fell(best.fell());
  if (best.has_walking()) o.set_walking(best.walking());
  o.set_evaluations(static_cast<std::int32_t>(d.evaluations()));
  o.set_generations(static_cast<std::int32_t>(d.generations()));
  o.set_stop(d.stop_name());
  o.set_stop_reason(d.stop_reason());
  if (robust) {
    *o.mutable_hand_tuned() = Outcome(d.validation().hand_episode());
    *o.mutable_robust() = Robust(d, c);
  } else if (d.has_initial()) {
    *o.mutable_hand_tuned() = Outcome(d.initial());
  }
  *o.mutable_restarts() = d.restarts();
  return o;
}

// One robot trial: who ran it, its trace files and its episode.
pb::RobotTrialResults Trial(const pb::Result& t) {
  pb::RobotTrialResults o;
  o.set_worker(t.worker_id());
  o.set_trace(t.trace_file());
  o.set_error(t.error());
  *o.mutable_episode() = Outcome(t.episode());
  const std::string& f = t.trace_file();
  if (f.size() > 4 && f.compare(f.size() - 4, 4, ".csv") == 0) {
    o.set_events(f.substr(0, f.size() - 4) + "_events.csv");
  }
  if (t.has_trace()) {
    o.set_trace_rows(static_cast<int32_t>(t.trace().rows()));
    o.set_trace_row_stride(static_cast<int32_t>(t.trace().row_stride()));
  }
  return o;
}

}  // namespace

pb::RobotStageResults RobotResults(const pb::RobotStageResult& r) {
  pb::RobotStageResults o;
  SetFinite(r.speed(), [&](double v) { o.set_speed(v); });
  for (double v : r.gains()) o.add_gains(v);
  pb::RobotGateResults* g = o.mutable_gate();
  g->set_passed(r.gate().passed());
  g->set_evidence(r.gate().evidence());
  g->set_scenarios(r.gate_scenarios().scenarios());
  g->set_scenarios_walking(r.gate_scenarios().walking());
  *o.mutable_sim() = Outcome(r.sim_nominal());
  if (!r.skipped().empty()) o.set_skipped(r.skipped());
  o.set_trials_run(r.trials_size());
  o.set_trials_walking(r.trials_walking());
  SetFinite(r.robot_cot_mean(), [&](double v) { o.set_robot_cot_mean(v); });
  SetFinite(r.robot_speed_error_mean(), [&](double v) { o.set_robot_speed_error_mean(v); });
  SetFinite(r.sim_nominal().cot(), [&](double v) { o.set_sim_cot(v); });
  SetFinite(r.sim_nominal().speed_error(), [&](double v) { o.set_sim_speed_error(v); });
  for (const pb::Result& t : r.trials()) *o.add_trials() = Trial(t);
  for (const pb::Result& t : r.aborted_trials()) *o.add_aborted_trials() = Trial(t);
  return o;
}

pb::ResultsFile Results(const pb::SweepCheckpoint& state) {
  const pb::JobConfig& c = state.config();
  pb::ResultsFile out;
  out.set_job_id(c.job_id());
  out.set_objective(c.objective());
  out.set_seed(c.seed());
  // Sorted by speed for the tables; each entry says how it was found.
  std::vector<const pb::StageResult*> done;
  for (const auto& d : state.done()) done.push_back(&d);
  std::sort(done.begin(), done.end(), [](auto* a, auto* b) { return a->speed() < b->speed(); });
  for (const pb::StageResult* d : done) {
    pb::SpeedResults& s = *out.add_speeds() = Speed(*d, c);
    if (c.objective() == pb::OBJECTIVE_GAIT_DESIGN && d->best_x_size() == control::kDesignDim) {
      *s.mutable_design() = control::DesignFromUnit(
          std::span<const double>(d->best_x().data(), d->best_x().size()), d->speed());
    }
  }
  for (const pb::RobotStageResult& r : state.robot()) *out.add_robot() = RobotResults(r);
  return out;
}

std::string ResultsJson(const pb::SweepCheckpoint& state) {
  // Deterministic bytes sort the gains' map keys; the printer keeps their order.
  const std::string bytes = wire::DeterministicBytes(Results(state));
  static const std::unique_ptr<google::protobuf::util::TypeResolver> resolver(
      google::protobuf::util::NewTypeResolverForDescriptorPool(
          kTypeUrlPrefix, google::protobuf::DescriptorPool::generated_pool()));
  google::protobuf::util::JsonPrintOptions options;
  options.add_whitespace = true;
  options.preserve_proto_field_names = true;
  std::string json;
  const auto status = google::protobuf::util::BinaryToJsonString(
      resolver.get(),
      std::string(kTypeUrlPrefix) + "/" + pb::ResultsFile::descriptor()->full_name(), bytes, &json,
      options);
  if (!status.ok()) throw std::runtime_error("results.json: " + status.ToString());
  return json;
}

std::string CsvHeader(const pb::JobConfig& c) {
  std::string h = "speed,kind,generation,index,scenario,task_id";
  if (c.objective() == pb::OBJECTIVE_EPISODE) {
    for (const control::GainField& f : control::kGainFields) h += fmt::format(",{}", f.name);
    for (const std::string& p : c.codesign().parameters()) h += fmt::format(",{}_scale", p);
  } else if (c.objective() == pb::OBJECTIVE_GAIT_DESIGN) {
    // The design's fields, in unit coordinates of control::DesignBoxFor.
    const auto* d = pb::GaitDesign::descriptor();
    for (int i = 0; i < d->field_count(); ++i) h += fmt::format(",{}", d->field(i)->name());
  } else {
    for (int i = 0; i < c.search().initial_size(); ++i) h += fmt::format(",x{}", i);
  }
  return h + ",cost,told_cost,cot,mean_speed,speed_error,fell,walking,steps,scuffs,error\n";
}

// One evaluation; `scenario` is the task's scenario index (empty for a nominal episode).
std::string CsvRow(double speed, const char* kind, std::int64_t generation, int index,
                   const pb::Task& task, const pb::Result& r, double told) {
  const std::string scenario =
      task.has_scenario() ? std::to_string(task.scenario().index()) : std::string();
  std::string row = fmt::format("{},{},{},{},{},{}", Num(speed), kind, generation, index, scenario,
                                task.task_id());
  for (double v : task.x()) row += fmt::format(",{}", Num(v));
  const pb::EpisodeResult& e = r.episode();
  const bool has_episode = r.has_episode();
  row += fmt::format(",{},{}", Num(r.cost()), Num(told));
  if (has_episode) {
    row += fmt::format(",{},{},{},{},{},{},{}", Num(e.cot()), Num(e.mean_speed()),
                       Num(e.speed_error()), e.fell() ? 1 : 0, e.walking() ? 1 : 0, e.steps(),
                       e.scuffs());
  } else {
    row += ",,,,,,,";
  }
  std::string err = r.error();
  std::replace(err.begin(), err.end(), ',', ';');
  std::replace(err.begin(), err.end(), '\n', ' ');
  return fmt::format("{},{}\n", row, err);
}

void AppendCsv(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::app);
  out << text;
  out.flush();
  if (!out) throw std::runtime_error("cannot append to " + path.string());
}

}  // namespace ramone::coordinator

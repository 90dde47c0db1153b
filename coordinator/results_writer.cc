#include "coordinator/results_writer.h"

#include <google/protobuf/descriptor.h>
#include <google/protobuf/util/json_util.h>
#include <google/protobuf/util/type_resolver.h>
#include <google/protobuf/util/type_resolver_util.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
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

using google::protobuf::FieldDescriptor;
using google::protobuf::Message;
using google::protobuf::Reflection;

// Copies element `i` of `f` in `from` (i < 0: the singular value) into `t` of `to`, converting
// between the integer widths; a singular double that is not finite is left unset.
void CopyScalar(const Message& from, const FieldDescriptor* f, int i, Message* to,
                const FieldDescriptor* t) {
  const Reflection& fr = *from.GetReflection();
  const Reflection& tr = *to->GetReflection();
  const bool rep = i >= 0;
  auto integer = [&]() -> std::int64_t {
    switch (f->cpp_type()) {
      case FieldDescriptor::CPPTYPE_INT32:
        return rep ? fr.GetRepeatedInt32(from, f, i) : fr.GetInt32(from, f);
      case FieldDescriptor::CPPTYPE_INT64:
        return rep ? fr.GetRepeatedInt64(from, f, i) : fr.GetInt64(from, f);
      default:
        throw std::logic_error("results.json: " + f->full_name() + " is not an integer");
    }
  };
  switch (t->cpp_type()) {
    case FieldDescriptor::CPPTYPE_DOUBLE:
      if (rep) {
        tr.AddDouble(to, t, fr.GetRepeatedDouble(from, f, i));
      } else {
        SetFinite(fr.GetDouble(from, f), [&](double v) { tr.SetDouble(to, t, v); });
      }
      return;
    case FieldDescriptor::CPPTYPE_BOOL: {
      const bool v = rep ? fr.GetRepeatedBool(from, f, i) : fr.GetBool(from, f);
      rep ? tr.AddBool(to, t, v) : tr.SetBool(to, t, v);
      return;
    }
    case FieldDescriptor::CPPTYPE_STRING: {
      std::string v = rep ? fr.GetRepeatedString(from, f, i) : fr.GetString(from, f);
      rep ? tr.AddString(to, t, std::move(v)) : tr.SetString(to, t, std::move(v));
      return;
    }
    case FieldDescriptor::CPPTYPE_ENUM: {
      const int v = rep ? fr.GetRepeatedEnumValue(from, f, i) : fr.GetEnumValue(from, f);
      rep ? tr.AddEnumValue(to, t, v) : tr.SetEnumValue(to, t, v);
      return;
    }
    case FieldDescriptor::CPPTYPE_INT32: {
      const std::int64_t v = integer();
      if (v < std::numeric_limits<std::int32_t>::min() ||
          v > std::numeric_limits<std::int32_t>::max()) {
        throw std::range_error("results.json: " + f->full_name() + " does not fit " +
                               t->full_name());
      }
      const auto n = static_cast<std::int32_t>(v);
      rep ? tr.AddInt32(to, t, n) : tr.SetInt32(to, t, n);
      return;
    }
    case FieldDescriptor::CPPTYPE_INT64: {
      const std::int64_t v = integer();
      rep ? tr.AddInt64(to, t, v) : tr.SetInt64(to, t, v);
      return;
    }
    default:
      throw std::logic_error("results.json: " + t->full_name() + " has no scalar copy");
  }
}

bool IntegerType(const FieldDescriptor* f) {
  return f->cpp_type() == FieldDescriptor::CPPTYPE_INT32 ||
         f->cpp_type() == FieldDescriptor::CPPTYPE_INT64;
}

}  // namespace

void DeriveScalars(const Message& from, Message* to) {
  const auto* source = from.GetDescriptor();
  const auto* view = to->GetDescriptor();
  const Reflection& fr = *from.GetReflection();
  for (int n = 0; n < view->field_count(); ++n) {
    const FieldDescriptor* t = view->field(n);
    const FieldDescriptor* f = source->FindFieldByName(t->name());
    if (f == nullptr || t->cpp_type() == FieldDescriptor::CPPTYPE_MESSAGE ||
        f->cpp_type() == FieldDescriptor::CPPTYPE_MESSAGE) {
      continue;
    }
    const bool same_type = f->cpp_type() == t->cpp_type() && f->enum_type() == t->enum_type();
    if (f->is_repeated() != t->is_repeated() ||
        !(same_type || (IntegerType(f) && IntegerType(t)))) {
      throw std::logic_error("results.json: " + t->full_name() + " and " + f->full_name() +
                             " share a name but not a type");
    }
    if (f->is_repeated()) {
      for (int i = 0; i < fr.FieldSize(from, f); ++i) CopyScalar(from, f, i, to, t);
    } else if (!f->has_presence() || fr.HasField(from, f)) {
      CopyScalar(from, f, -1, to, t);
    }
  }
}

namespace {

// An episode's outcome (only the cost for an analytic result): the episode's figures, the
// result's cost; an abort's reason only for an aborted trial.
pb::EpisodeOutcome Outcome(const pb::Result& r) {
  pb::EpisodeOutcome o;
  if (r.has_episode()) {
    DeriveScalars(r.episode(), &o);
    if (!r.episode().aborted()) o.clear_abort_reason();
  }
  o.clear_cost();
  SetFinite(r.cost(), [&](double v) { o.set_cost(v); });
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
  DeriveScalars(s, &o);
  o.set_walking_fraction(s.walking() / static_cast<double>(std::max(1, s.scenarios())));
  return o;
}

// The name of coordinate `i` of an episode job's point: a gain's, then a co-design parameter's.
std::string CoordinateName(const pb::JobConfig& c, int i) {
  if (i >= 0 && i < control::kGainCount) {
    return std::string(control::kGainFields[static_cast<std::size_t>(i)].name);
  }
  const int j = i - control::kGainCount;
  if (j >= 0 && j < c.codesign().parameters_size()) return c.codesign().parameters(j);
  return "?";
}

// The final selection of a stage: its pick, and every recorded best point with its summaries.
pb::SelectionResults Selection(const pb::StageResult& d) {
  pb::SelectionResults o;
  DeriveScalars(d.selection(), &o);
  for (const pb::BestPoint& p : d.best_points()) {
    pb::SelectionCandidateResults* c = o.add_candidates();
    DeriveScalars(p, c);
    *c->mutable_training() = Summary(p.training());
    *c->mutable_selection() = Summary(p.selection());
  }
  const int pick = d.selection().pick();
  if (pick >= 0 && pick < d.best_points_size()) {
    *o.mutable_picked() = Summary(d.best_points(pick).selection());
  }
  return o;
}

// The robust part of a stage's entry.
pb::RobustResults Robust(const pb::StageResult& d, const pb::JobConfig& c) {
  const pb::Validation& v = d.validation();
  pb::RobustResults o;
  DeriveScalars(d, &o);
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
    DeriveScalars(sc.episode(), s);
    s->set_gain(CoordinateName(c, sc.gain()));
    SetFinite(sc.scale(), [&](double x) { s->set_scale(x); });
  }
  if (v.has_best_standing()) *o.mutable_standing() = Outcome(v.best_standing());
  if (v.has_hand_standing()) *o.mutable_hand_standing() = Outcome(v.hand_standing());
  if (d.has_selection()) *o.mutable_selection() = Selection(d);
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
  DeriveScalars(d, &o);
  *o.mutable_gains() = Gains(d, episode, k);
  if (episode && k > 0 && d.best_x_size() == control::kGainCount + k) {
    for (int j = 0; j < k; ++j) {
      (*o.mutable_design_scales())[c.codesign().parameters(j)] = d.best_x(control::kGainCount + j);
    }
  }
  // Robust stages: the figures of the nominal episode of the job's length (validation), the
  // cost the mean over the best's training scenarios.
  const bool robust = d.has_validation();
  pb::Result b = d.best();
  if (robust) *b.mutable_episode() = d.validation().best_episode();
  DeriveScalars(Outcome(b), &o);
  o.set_stop(d.stop_name());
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
  DeriveScalars(t, &o);
  o.set_worker(t.worker_id());
  o.set_trace(t.trace_file());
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
  DeriveScalars(r, &o);
  if (r.skipped().empty()) o.clear_skipped();
  pb::RobotGateResults* g = o.mutable_gate();
  DeriveScalars(r.gate(), g);
  g->set_scenarios(r.gate_scenarios().scenarios());
  g->set_scenarios_walking(r.gate_scenarios().walking());
  *o.mutable_sim() = Outcome(r.sim_nominal());
  o.set_trials_run(r.trials_size());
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

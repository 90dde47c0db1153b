#include "coordinator/results_writer.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <stdexcept>
#include <vector>

#include "control/gains.h"
#include "coordinator/robot_validation.h"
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

std::string JsonNum(double v) { return std::isfinite(v) ? fmt::format("{:.17g}", v) : "null"; }

std::string JsonString(const std::string& s) {
  std::string out = "\"";
  for (char ch : s) {
    if (ch == '"' || ch == '\\') {
      out += '\\';
      out += ch;
    } else if (static_cast<unsigned char>(ch) < 0x20) {
      out += fmt::format("\\u{:04x}", static_cast<int>(ch));
    } else {
      out += ch;
    }
  }
  return out + "\"";
}

// The JSON object of one episode outcome (nulls for analytic results).
std::string OutcomeJson(const pb::Result& r) {
  const pb::EpisodeResult& e = r.episode();
  if (!r.has_episode()) {
    return fmt::format(
        "{{\"cost\": {}, \"cot\": null, \"mean_speed\": null, \"speed_error\": null, "
        "\"fell\": null, \"walking\": null}}",
        JsonNum(r.cost()));
  }
  return fmt::format(
      "{{\"cost\": {}, \"cot\": {}, \"mean_speed\": {}, \"speed_error\": {}, \"fell\": {}, "
      "\"walking\": {}, \"steps\": {}, \"scuffs\": {}, \"fall_reason\": {}}}",
      JsonNum(r.cost()), JsonNum(e.cot()), JsonNum(e.mean_speed()), JsonNum(e.speed_error()),
      e.fell() ? "true" : "false", e.walking() ? "true" : "false", e.steps(), e.scuffs(),
      JsonString(e.fall_reason()));
}

pb::Result EpisodeAsResult(const pb::EpisodeResult& e) {
  pb::Result r;
  r.set_cost(e.cost());
  *r.mutable_episode() = e;
  return r;
}

std::string SummaryJson(const pb::ScenarioSummary& s) {
  const double n = std::max(1, s.scenarios());
  return fmt::format(
      "{{\"scenarios\": {}, \"walking\": {}, \"walking_fraction\": {}, \"falls\": {}, "
      "\"errors\": {}, \"cost_mean\": {}, \"cot_mean\": {}, \"cot_p90\": {}, "
      "\"abs_speed_error_mean\": {}, \"abs_speed_error_p90\": {}, \"scuffs\": {}, "
      "\"steps\": {}}}",
      s.scenarios(), s.walking(), JsonNum(s.walking() / n), s.falls(), s.errors(),
      JsonNum(s.cost_mean()), JsonNum(s.cot_mean()), JsonNum(s.cot_p90()),
      JsonNum(s.abs_speed_error_mean()), JsonNum(s.abs_speed_error_p90()), s.scuffs(), s.steps());
}

// The robust part of a stage's entry in results.json.
std::string RobustJson(const pb::StageResult& d) {
  const pb::Validation& v = d.validation();
  std::string sens = "[";
  for (int i = 0; i < v.sensitivity_size(); ++i) {
    const pb::SensitivityCase& c = v.sensitivity(i);
    sens += fmt::format(
        "{}{{\"gain\": \"{}\", \"scale\": {}, \"walking\": {}, \"fell\": {}, "
        "\"fall_time\": {}, \"cot\": {}}}",
        i ? ", " : "",
        c.gain() >= 0 && c.gain() < control::kGainCount
            ? control::kGainFields[static_cast<std::size_t>(c.gain())].name
            : "?",
        JsonNum(c.scale()), c.episode().walking() ? "true" : "false",
        c.episode().fell() ? "true" : "false", JsonNum(c.episode().fall_time()),
        JsonNum(c.episode().cot()));
  }
  sens += "]";
  return fmt::format(
      "{{\"best_generation\": {}, \"training\": {}, \"hand_training\": {}, "
      "\"validation_scenarios\": {}, \"validation\": {}, \"hand_validation\": {}, "
      "\"nominal_duration_s\": {}, \"nominal\": {}, \"hand_nominal\": {}, "
      "\"sensitivity\": {}}}",
      d.best_generation(), SummaryJson(d.best_training()),
      d.has_initial_training() ? SummaryJson(d.initial_training()) : std::string("null"),
      v.scenarios(), SummaryJson(v.best()), SummaryJson(v.hand()), JsonNum(v.duration_s()),
      OutcomeJson(EpisodeAsResult(v.best_nominal())),
      OutcomeJson(EpisodeAsResult(v.hand_nominal())), sens);
}

}  // namespace

std::string CsvHeader(const pb::JobConfig& c) {
  std::string h = "speed,kind,generation,index,scenario,task_id";
  if (c.objective() == pb::OBJECTIVE_EPISODE) {
    for (const control::GainField& f : control::kGainFields) h += fmt::format(",{}", f.name);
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

std::string ResultsJson(const pb::SweepCheckpoint& state) {
  const pb::JobConfig& c = state.config();
  const bool episode = c.objective() == pb::OBJECTIVE_EPISODE;
  // Sorted by speed for the tables; each entry says how it was found.
  std::vector<const pb::StageResult*> done;
  for (const auto& d : state.done()) done.push_back(&d);
  std::sort(done.begin(), done.end(), [](auto* a, auto* b) { return a->speed() < b->speed(); });
  std::string out =
      fmt::format("{{\"job_id\": {}, \"objective\": {}, \"seed\": {}, \"speeds\": [",
                  JsonString(c.job_id()), JsonString(pb::Objective_Name(c.objective())), c.seed());
  for (std::size_t i = 0; i < done.size(); ++i) {
    const pb::StageResult& d = *done[i];
    std::string gains;
    if (episode && d.best_x_size() == control::kGainCount) {
      gains = "{";
      for (int j = 0; j < control::kGainCount; ++j) {
        gains += fmt::format("{}\"{}\": {}", j ? ", " : "",
                             control::kGainFields[static_cast<std::size_t>(j)].name,
                             JsonNum(d.best_x(j)));
      }
      gains += "}";
    } else {
      gains = "[";
      for (int j = 0; j < d.best_x_size(); ++j)
        gains += fmt::format("{}{}", j ? ", " : "", JsonNum(d.best_x(j)));
      gains += "]";
    }
    // Robust stages: the figures of the nominal episode of the job's length (validation), the
    // cost the mean over the best's training scenarios.
    const bool robust = d.has_validation();
    pb::Result b = d.best();
    if (robust) *b.mutable_episode() = d.validation().best_episode();
    const pb::EpisodeResult& e = b.episode();
    const auto field = [&](double v) { return b.has_episode() ? JsonNum(v) : std::string("null"); };
    const auto flag = [&](bool v) {
      return b.has_episode() ? std::string(v ? "true" : "false") : "null";
    };
    out += fmt::format(
        "{}\n  {{\"speed\": {}, \"gains\": {}, \"cost\": {}, \"cot\": {}, \"mean_speed\": {}, "
        "\"speed_error\": {}, \"fell\": {}, \"walking\": {}, \"evaluations\": {}, "
        "\"generations\": {}, \"stop\": {}, \"stop_reason\": {}, \"hand_tuned\": {}{}}}",
        i ? "," : "", JsonNum(d.speed()), gains, JsonNum(b.cost()), field(e.cot()),
        field(e.mean_speed()), field(e.speed_error()), flag(e.fell()), flag(e.walking()),
        d.evaluations(), d.generations(), JsonString(d.stop_name()), JsonString(d.stop_reason()),
        robust            ? OutcomeJson(EpisodeAsResult(d.validation().hand_episode()))
        : d.has_initial() ? OutcomeJson(d.initial())
                          : std::string("null"),
        robust ? ", \"robust\": " + RobustJson(d) : std::string());
  }
  out += "\n]";
  if (c.has_robot_validation()) {
    out += ", \"robot\": [";
    for (int i = 0; i < state.robot_size(); ++i) {
      out += fmt::format("{}\n  {}", i ? "," : "", RobotStageJson(state.robot(i)));
    }
    out += "\n]";
  }
  return out + "}\n";
}

}  // namespace ramone::coordinator

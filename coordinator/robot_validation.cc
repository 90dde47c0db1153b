#include "coordinator/robot_validation.h"

#include "spdlog/fmt/fmt.h"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace ramone::coordinator {
namespace {

constexpr double kRobotPeriod = 0.001;  // s, RAMone's control period (docs/robot-protocol.md)

std::string JsonNum(double v) { return std::isfinite(v) ? fmt::format("{:.17g}", v) : "null"; }

std::string JsonText(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      out += fmt::format("\\u{:04x}", static_cast<int>(static_cast<unsigned char>(c)));
    } else {
      out += c;
    }
  }
  return out + "\"";
}

std::string EpisodeJson(const pb::EpisodeResult& e) {
  return fmt::format(
      "{{\"walking\": {}, \"fell\": {}, \"cot\": {}, \"mean_speed\": {}, \"speed_error\": {}, "
      "\"steps\": {}, \"energy_j\": {}, \"distance_m\": {}, \"aborted\": {}, \"reason\": {}}}",
      e.walking() ? "true" : "false", e.fell() ? "true" : "false", JsonNum(e.cot()),
      JsonNum(e.mean_speed()), JsonNum(e.speed_error()), e.steps(), JsonNum(e.energy_j()),
      JsonNum(e.distance_m()), e.aborted() ? "true" : "false",
      JsonText(e.aborted() ? e.abort_reason() : e.fall_reason()));
}

// One robot trial: who ran it, its trace files (paths relative to the run directory once the
// coordinator has them; else the worker's own file name, or empty) and its episode.
std::string TrialJson(const pb::Result& t) {
  std::string events;
  const std::string& f = t.trace_file();
  if (f.size() > 4 && f.compare(f.size() - 4, 4, ".csv") == 0) {
    events = f.substr(0, f.size() - 4) + "_events.csv";
  }
  return fmt::format(
      "{{\"worker\": {}, \"trace\": {}, \"events\": {}, \"trace_rows\": {}, "
      "\"trace_row_stride\": {}, \"error\": {}, \"episode\": {}}}",
      JsonText(t.worker_id()), JsonText(f), JsonText(events), t.trace().rows(),
      t.has_trace() ? t.trace().row_stride() : 0, JsonText(t.error()), EpisodeJson(t.episode()));
}

}  // namespace

pb::RobotValidationConfig ResolveRobotValidation(const pb::RobotValidationConfig& config,
                                                 const pb::JobConfig& job) {
  if (job.objective() != pb::OBJECTIVE_EPISODE) {
    throw std::invalid_argument("robot_validation: only the episode objective runs on a robot");
  }
  pb::RobotValidationConfig r = config;
  if (!r.has_trials()) r.set_trials(3);
  if (!r.has_duration_s()) {
    r.set_duration_s(job.episode().has_duration_s() ? job.episode().duration_s() : 7.0);
  }
  if (!r.has_task_timeout_s()) r.set_task_timeout_s(900.0);
  if (!r.has_gate_scenarios()) {
    r.set_gate_scenarios(job.has_robustness() ? job.robustness().validation_scenarios() : 0);
  }
  if (r.gate_scenarios() > 0 && !job.has_robustness()) {
    throw std::invalid_argument(
        "robot_validation.gate_scenarios: the job has no robustness section to draw them from");
  }
  if (!r.has_gate_min_walking()) r.set_gate_min_walking(1.0);
  return r;
}

pb::EpisodeConfig RobotEpisodeConfig(const pb::JobConfig& resolved) {
  pb::EpisodeConfig e = resolved.episode();
  e.set_start(pb::START_STANDING);
  e.set_control_period_s(kRobotPeriod);
  e.set_duration_s(resolved.robot_validation().duration_s());
  return e;
}

pb::Task RobotStageTask(const pb::JobConfig& resolved, std::uint64_t task_id, double speed,
                        const std::vector<double>& gains, const pb::Scenario* scenario,
                        const pb::SimGate* gate) {
  pb::Task t;
  t.set_task_id(task_id);
  t.set_job_id(resolved.job_id());
  t.set_objective(pb::OBJECTIVE_EPISODE);
  for (double v : gains) t.add_x(v);
  t.set_speed(speed);
  *t.mutable_episode() = RobotEpisodeConfig(resolved);
  *t.mutable_model() = resolved.model();
  t.set_gait_library(resolved.gait_library());
  if (scenario != nullptr) *t.mutable_scenario() = *scenario;
  if (gate != nullptr) *t.mutable_sim_gate() = *gate;
  return t;
}

pb::SimGate DecideSimGate(const pb::RobotValidationConfig& rv, double speed,
                          const std::vector<double>& gains, const pb::EpisodeResult& nominal,
                          const pb::ScenarioSummary& scenarios) {
  pb::SimGate g;
  g.set_speed(speed);
  for (double v : gains) g.add_gains(v);
  g.set_start(pb::START_STANDING);
  const int n = scenarios.scenarios();
  const bool scen_ok =
      n == 0 || static_cast<double>(scenarios.walking()) >= rv.gate_min_walking() * n - 1e-9;
  g.set_passed(nominal.walking() && scen_ok);
  g.set_evidence(fmt::format(
      "standing start, 1 ms period, {:g} s: nominal {} (CoT {:.4g}, speed error {:+.3f} m/s{}); "
      "{}/{} held-out scenarios walking (needed {:g} %)",
      rv.duration_s(), nominal.walking() ? "walks" : "does not walk", nominal.cot(),
      nominal.speed_error(), nominal.fell() ? ", fell: " + nominal.fall_reason() : "",
      scenarios.walking(), n, 100.0 * rv.gate_min_walking()));
  return g;
}

void SummarizeTrials(const std::vector<pb::Result>& trials, pb::RobotStageResult* out) {
  out->clear_trials();
  int walking = 0;
  double cot = 0.0, err = 0.0;
  for (const pb::Result& r : trials) {
    *out->add_trials() = r;
    if (r.error().empty() && !r.aborted() && r.episode().walking()) {
      ++walking;
      cot += r.episode().cot();
      err += r.episode().speed_error();
    }
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  out->set_trials_walking(walking);
  out->set_robot_cot_mean(walking > 0 ? cot / walking : nan);
  out->set_robot_speed_error_mean(walking > 0 ? err / walking : nan);
}

std::string RobotStageJson(const pb::RobotStageResult& r) {
  std::string gains = "[";
  for (int i = 0; i < r.gains_size(); ++i) gains += fmt::format("{}{}", i ? ", " : "", JsonNum(r.gains(i)));
  gains += "]";
  std::string trials = "[";
  for (int i = 0; i < r.trials_size(); ++i) trials += (i ? ", " : "") + TrialJson(r.trials(i));
  trials += "]";
  std::string aborted = "[";
  for (int i = 0; i < r.aborted_trials_size(); ++i) {
    aborted += (i ? ", " : "") + TrialJson(r.aborted_trials(i));
  }
  aborted += "]";
  const pb::ScenarioSummary& s = r.gate_scenarios();
  return fmt::format(
      "{{\"speed\": {}, \"gains\": {}, \"gate\": {{\"passed\": {}, \"evidence\": {}, "
      "\"scenarios\": {}, \"scenarios_walking\": {}}}, \"sim\": {}, \"skipped\": {}, "
      "\"trials_run\": {}, \"trials_walking\": {}, \"robot_cot_mean\": {}, "
      "\"robot_speed_error_mean\": {}, \"sim_cot\": {}, \"sim_speed_error\": {}, "
      "\"trials\": {}, \"aborted_trials\": {}}}",
      JsonNum(r.speed()), gains, r.gate().passed() ? "true" : "false",
      JsonText(r.gate().evidence()), s.scenarios(), s.walking(), EpisodeJson(r.sim_nominal()),
      r.skipped().empty() ? "null" : JsonText(r.skipped()), r.trials_size(), r.trials_walking(),
      JsonNum(r.robot_cot_mean()), JsonNum(r.robot_speed_error_mean()),
      JsonNum(r.sim_nominal().cot()), JsonNum(r.sim_nominal().speed_error()), trials, aborted);
}

}  // namespace ramone::coordinator

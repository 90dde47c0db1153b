#include "coordinator/robot_validation.h"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "control/episode_params.h"

namespace ramone::coordinator {
namespace {

constexpr double kRobotPeriod = 0.001;  // s, RAMone's control period (docs/robot-protocol.md)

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
  return control::ToTaskProto(control::ResolveEpisodeParams(e));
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

pb::SimGate SimGateSettings(const pb::JobConfig& resolved, double speed,
                            const std::vector<double>& gains) {
  const pb::RobotValidationConfig& rv = resolved.robot_validation();
  pb::SimGate g;
  g.set_speed(speed);
  for (double v : gains) g.add_gains(v);
  g.set_start(pb::START_STANDING);
  *g.mutable_episode() = RobotEpisodeConfig(resolved);
  g.set_gait_library(resolved.gait_library());
  *g.mutable_model() = resolved.model();
  g.set_scenarios(rv.gate_scenarios());
  g.set_min_walking(rv.gate_min_walking());
  if (rv.gate_scenarios() > 0) {
    *g.mutable_robustness() = resolved.robustness();
    g.set_seed(resolved.seed());
  }
  return g;
}

void SummarizeTrials(const std::vector<pb::Result>& trials, pb::RobotStageResult* out) {
  out->clear_trials();
  int walking = 0;
  double cot = 0.0, err = 0.0;
  for (const pb::Result& r : trials) {
    *out->add_trials() = r;
    if (r.error().empty() && !r.episode().aborted() && r.episode().walking()) {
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

}  // namespace ramone::coordinator

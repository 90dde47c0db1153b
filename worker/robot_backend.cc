#include "worker/robot_backend.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <span>
#include <stdexcept>
#include <string>
#include <thread>

#include "control/episode.h"
#include "control/episode_params.h"
#include "control/gains.h"
#include "control/hzd_controller.h"
#include "control/standing_start.h"
#include "worker/robot/clock.h"

namespace ramone::worker {
namespace {

robot::UdpRobotConfig LinkConfig(const RobotBackendOptions& o) {
  robot::UdpRobotConfig c;
  c.robot = o.robot;
  c.watchdog_s = o.limits.watchdog_s;
  c.connect_timeout_s = o.connect_timeout_s;
  c.model = o.model;
  return c;
}

robot::Reset ResetFor(const sim::RobotState& s, robot::ResetMode mode) {
  robot::Reset r;
  r.mode = mode;
  const double v[18] = {s.q.x,
                        s.q.y,
                        s.q.pitch,
                        s.q_dot.x,
                        s.q_dot.y,
                        s.q_dot.pitch,
                        s.q.joint[0],
                        s.q.joint[1],
                        s.q.joint[2],
                        s.q.joint[3],
                        s.q_dot.joint[0],
                        s.q_dot.joint[1],
                        s.q_dot.joint[2],
                        s.q_dot.joint[3],
                        s.motor[0],
                        s.motor[1],
                        s.motor[2],
                        s.motor[3]};
  for (int i = 0; i < 18; ++i) r.state[i] = v[i];
  return r;
}

// What the operator reads before a trial.
std::string Instructions(const pb::Task& task, const sim::RobotState& start, bool standing) {
  char buf[1024];
  std::snprintf(
      buf, sizeof(buf),
      "Trial: task %llu attempt %u, speed %.2f m/s, gains k_fc %.4g k_fp %.4g k_hip %.4g "
      "k_knee %.4g.\n"
      "Reset: motors are off. %s\n"
      "  main body pitch %.3f rad (negative leans forward), hip height %.3f m\n"
      "  leg 0 (front): hip %.3f rad, knee %.3f rad;  leg 1 (rear): hip %.3f rad, knee %.3f rad\n"
      "  both feet on the ground, the robot at rest, the planarizer's track clear ahead for "
      "at least %.1f m.\n",
      static_cast<unsigned long long>(task.task_id()), task.attempt(), task.speed(), task.x(0),
      task.x(1), task.x(2), task.x(3),
      standing ? "Place the robot standing in this pose on the planarizer:"
               : "(emulator) the model is placed on the gait's orbit:",
      start.q.pitch, start.q.y, start.q.joint[0], start.q.joint[1], start.q.joint[2],
      start.q.joint[3], 1.5 * task.speed() * 7.0 + 0.5);
  return buf;
}

}  // namespace

std::string SimGateRefusal(const pb::Task& task) {
  if (!task.has_sim_gate()) return "the task carries no sim-gate";
  const pb::SimGate& g = task.sim_gate();
  if (!g.passed()) return "the gains did not pass robust validation in simulation";
  if (g.start() != pb::START_STANDING) return "the sim-gate was not passed from standing";
  if (g.speed() != task.speed()) return "the sim-gate is for another speed";
  if (g.gains_size() != task.x_size()) return "the sim-gate is for other gains";
  for (int i = 0; i < task.x_size(); ++i) {
    if (g.gains(i) != task.x(i)) return "the sim-gate is for other gains";
  }
  return "";
}

RobotBackend::RobotBackend(const RobotBackendOptions& options)
    : options_(options),
      link_(LinkConfig(options)),
      paced_(&link_, 1.0, 20000),
      supervisor_(&paced_, options.model, options.limits, options.estop, {1, 1, 1, 1}),
      limiter_(options.max_trials_per_hour),
      trace_(options.model, 20000) {
  if (!options_.gaits) throw std::invalid_argument("robot backend: no gait library");
  const control::Status st = link_.Init();
  if (!st.ok()) {
    throw std::runtime_error(std::string("robot backend: cannot reach the robot at ") +
                             options_.robot.host + ":" + std::to_string(options_.robot.port) +
                             ": " + st.message);
  }
  if (options_.auto_confirm && !link_.is_emulator()) {
    throw std::invalid_argument(
        "--auto-confirm is only allowed against the emulator; this robot is not one");
  }
  if (!options_.auto_confirm && !options_.confirm) {
    throw std::invalid_argument("robot backend: no operator confirmation and no --auto-confirm");
  }
  // The pacing and the supervisor need what the robot told us.
  const double period_us = link_.period() * 1e6;
  paced_ = robot::PacedRobot(&link_, link_.info().time_scale,
                             static_cast<std::size_t>(std::lround(20.0 / link_.period())));
  supervisor_ = robot::SafetySupervisor(&paced_, options_.model, options_.limits, options_.estop,
                                        link_.info().torque_constant);
  trace_ = robot::TrialTrace(options_.model,
                             static_cast<std::size_t>(std::lround(20.0 / link_.period())));
  spdlog::info("robot backend: connected to {}:{} ({}), period {:.0f} us, time scale {}",
               options_.robot.host, options_.robot.port, link_.is_emulator() ? "emulator" : "robot",
               period_us, link_.info().time_scale);
}

pb::Result RobotBackend::Evaluate(const pb::Task& task) {
  const auto wall_start = std::chrono::steady_clock::now();
  pb::Result result = UnscoredResult(task);
  auto finish = [&]() {
    result.set_wall_time(
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count());
    return result;
  };
  control::Gains gains;
  control::EpisodeParams params;
  try {
    if (task.objective() != pb::OBJECTIVE_EPISODE) {
      throw std::invalid_argument("task.objective " + pb::Objective_Name(task.objective()) +
                                  " is not OBJECTIVE_EPISODE");
    }
    if (task.x_size() != 4) throw std::invalid_argument("task.x must hold the four gains");
    gains = control::GainsFromValues(std::span<const double>(task.x().data(), task.x().size()));
    control::ValidateGains(gains);
    if (!std::isfinite(task.speed()) || !(task.speed() > 0)) {
      throw std::invalid_argument("task.speed must be finite and > 0");
    }
    params = control::FromTaskProto(task.episode());
  } catch (const std::exception& e) {
    result.set_error(e.what());
    return finish();
  }
  if (const std::string why = SimGateRefusal(task); !why.empty()) {
    spdlog::warn("robot backend: task {} refused: {}", task.task_id(), why);
    result.set_error("refused: " + why);
    return finish();
  }
  const bool standing = params.start == control::EpisodeStart::kStanding;
  if (!standing && !link_.is_emulator()) {
    result.set_error("refused: on the robot an episode must start standing (episode.start)");
    return finish();
  }
  if (std::abs(params.control_period_s - link_.period()) > 1e-9) {
    result.set_error("refused: episode.control_period_s " +
                     std::to_string(params.control_period_s) + " is not the robot's period " +
                     std::to_string(link_.period()));
    return finish();
  }

  const control::Gait& gait = options_.gaits->ForSpeed(task.speed());
  sim::RobotState start;
  try {
    start = standing
                ? control::StandingStartState(control::PlanStandingStart(
                      options_.model, control::StandingStartGait(*options_.gaits, task.speed())))
                : control::InitialRobotState(options_.model, gait, 0);
  } catch (const std::invalid_argument& e) {
    result.set_error(std::string("refused: ") + e.what());
    return finish();
  }

  // The cap on trials per hour.
  auto now_s = [] { return static_cast<double>(robot::MonotonicNs()) * 1e-9; };
  for (double wait = limiter_.WaitBefore(now_s()); wait > 0.0;
       wait = limiter_.WaitBefore(now_s())) {
    spdlog::info("robot backend: {} trials in the last hour (cap {}); next trial in {:.0f} s",
                 limiter_.in_window(now_s()), options_.max_trials_per_hour, wait);
    std::this_thread::sleep_for(std::chrono::duration<double>(std::min(wait, 5.0)));
    if (options_.estop != nullptr && options_.estop->load()) break;
  }

  auto aborted = [&](const std::string& why) {
    result.set_aborted(true);
    result.mutable_episode()->set_aborted(true);
    result.mutable_episode()->set_abort_reason(why);
    result.set_cost(std::numeric_limits<double>::infinity());
    return finish();
  };
  if (options_.estop != nullptr && options_.estop->load()) return aborted("emergency stop engaged");

  // Reset, then the operator.
  const control::Status rs = link_.RequestReset(
      ResetFor(start, standing ? robot::ResetMode::kStanding : robot::ResetMode::kState));
  if (!rs.ok()) return aborted(std::string("reset: ") + rs.message);
  const std::string text = Instructions(task, start, standing);
  if (options_.auto_confirm) {
    spdlog::info("robot backend (auto-confirm, emulator): {}", text);
    robot::SleepUntilNs(robot::MonotonicNs() + 20000000);  // let the reset arrive
  } else if (!options_.confirm(text)) {
    return aborted("the operator declined the trial");
  }

  limiter_.Start(now_s());
  ++trials_;
  if (!robot::TryRealtimePriority(80)) {
    spdlog::warn("robot backend: no real-time priority for the control loop (not permitted)");
  }
  trace_.Clear();
  struct Recorder {
    robot::TrialTrace* trace;
    const robot::SafetySupervisor* supervisor;
    const robot::PacedRobot* paced;
    static void AfterStep(void* self, const control::Sensors& s, long, bool) {
      auto* r = static_cast<Recorder*>(self);
      r->trace->Add(s, r->supervisor->last_sent(), r->paced->last_start_error_s());
    }
  } recorder{&trace_, &supervisor_, &paced_};
  control::EpisodeHooks hooks;
  hooks.user = &recorder;
  hooks.after_step = &Recorder::AfterStep;
  if (trial_running_) trial_running_(true);
  const pb::EpisodeResult episode = control::RunEpisode(
      &supervisor_, options_.model, *options_.gaits, gains, task.speed(), params, hooks);
  if (trial_running_) trial_running_(false);
  *result.mutable_episode() = episode;
  const robot::CycleTiming& t = paced_.timing();
  spdlog::info(
      "robot backend: trial {} {}: cost {:.4g}, {} steps, speed {:.3f} m/s; cycle start "
      "error median {:.1f} us p99 {:.1f} us max {:.1f} us, {} overruns; link: {} states, {} "
      "missed, {} malformed",
      task.task_id(), episode.aborted() ? "ABORTED (" + episode.abort_reason() + ")" : "done",
      episode.cost(), episode.steps(), episode.mean_speed(), t.Median() * 1e6,
      t.Percentile(99) * 1e6, t.Max() * 1e6, t.overruns, link_.stats().states, link_.stats().missed,
      link_.stats().malformed);
  const std::string end_reason = episode.aborted() ? "aborted: " + episode.abort_reason()
                                 : episode.fell()  ? "fell: " + episode.fall_reason()
                                                   : "completed";
  if (options_.max_trace_bytes > 0) {
    *result.mutable_trace() =
        trace_.Pack(supervisor_.events(), end_reason, options_.max_trace_bytes);
    const pb::RobotTrace& tr = result.trace();
    if (tr.row_stride() > 1) {
      spdlog::warn(
          "robot backend: trial {}'s trace ({} rows) does not fit the result's cap of {} bytes "
          "compressed (--max-trace-mib): sending every {}th row ({} bytes){}",
          task.task_id(), tr.rows(), options_.max_trace_bytes, tr.row_stride(),
          tr.samples().size() + tr.events().size(),
          options_.trace_dir.empty() ? "" : "; the full trace is in --trace-dir");
    }
  }
  if (!options_.trace_dir.empty()) {
    const std::string stem =
        "trial_" + std::to_string(task.task_id()) + "_" + std::to_string(task.attempt());
    try {
      trace_.Write(options_.trace_dir, stem, supervisor_.events(), end_reason);
      result.set_trace_file(stem + ".csv");
    } catch (const std::exception& e) {
      spdlog::error("robot backend: {}", e.what());
    }
  }
  if (episode.aborted()) return aborted(episode.abort_reason());
  result.set_cost(episode.cost());
  return finish();
}

}  // namespace ramone::worker

#include "worker/robot_backend.h"

#include <arpa/inet.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <thread>

#include "control/episode.h"
#include "control/episode_params.h"
#include "control/gains.h"
#include "control/hzd_controller.h"
#include "control/standing_start.h"
#include "spdlog/fmt/fmt.h"
#include "worker/robot/clock.h"
#include "worker/task_check.h"

namespace ramone::worker {
namespace {

robot::UdpRobotConfig LinkConfig(const RobotBackendOptions& o) {
  robot::UdpRobotConfig c;
  c.robot = o.robot;
  c.watchdog_s = o.limits.watchdog_s;
  c.connect_timeout_s = o.connect_timeout_s;
  c.model = o.model;
  // Another time scale only for an emulator on this host that the command line names; the
  // final current clamp at the supervisor's current factor.
  c.emulator_allowed = o.emulator && IsLoopbackAddress(o.robot.host);
  c.max_current =
      robot::DefaultMaxCurrents(o.model, c.nominal_bus_voltage, o.limits.current_factor);
  return c;
}

std::shared_ptr<const control::GaitLibrary> RequireGaits(const RobotBackendOptions& o) {
  if (!o.gaits) throw std::invalid_argument("robot backend: no gait library");
  return o.gaits;
}

}  // namespace

bool IsLoopbackAddress(const std::string& host) {
  in_addr a{};
  if (inet_pton(AF_INET, host.c_str(), &a) != 1) return false;
  return (ntohl(a.s_addr) >> 24) == 127;
}

std::string TrialPrompt(const pb::Task& task, const robot::GateVerdict& gate,
                        const sim::RobotState& start, bool standing) {
  const pb::EpisodeConfig& e = task.episode();
  const pb::EpisodeResult& n = gate.nominal;
  const int scen = gate.scenarios.scenarios();
  const std::string walked =
      scen > 0
          ? fmt::format("{}/{} held-out scenarios, the nominal episode {}",
                        gate.scenarios.walking(), scen, n.walking() ? "walks" : "does not walk")
          : std::string(n.walking() ? "the nominal episode walks"
                                    : "the nominal episode does not walk");
  std::string gains;
  for (int i = 0; i < control::kGainCount && i < task.x_size(); ++i) {
    gains += fmt::format(" {} {:.4g}", control::kGainFields[i].name, task.x(i));
  }
  return fmt::format(
      "Trial: task {} attempt {}, speed {:.2f} m/s, gains{}.\n"
      "Episode: {:g} s; it ends as a fall below {:.3f} m hip height, beyond {:.3f} rad pitch or "
      "after {:g} s without a step.\n"
      "Sim-gate (simulated on this worker{}): {:.0f} % walking ({}); simulated CoT {:.4g}, "
      "speed {:.3f} m/s, {} steps.\n"
      "Reset: motors are off. {}\n"
      "  main body pitch {:.3f} rad (negative leans forward), hip height {:.3f} m\n"
      "  leg 0 (front): hip {:.3f} rad, knee {:.3f} rad;  leg 1 (rear): hip {:.3f} rad, knee "
      "{:.3f} rad\n"
      "  both feet on the ground, the robot at rest, the planarizer's track clear ahead for at "
      "least {:.1f} m.\n",
      task.task_id(), task.attempt(), task.speed(), gains, e.duration_s(), e.min_hip_height_m(),
      e.max_pitch_rad(), e.stall_time_s(), gate.cached ? ", remembered from an earlier task" : "",
      100.0 * gate.walking_share(), walked, n.cot(), n.mean_speed(), n.steps(),
      standing ? "Place the robot standing in this pose on the planarizer:"
               : "(emulator) the model is placed on the gait's orbit:",
      start.q.pitch, start.q.y, start.q.joint[0], start.q.joint[1], start.q.joint[2],
      start.q.joint[3], 1.5 * task.speed() * e.duration_s() + 0.5);
}

RobotBackend::RobotBackend(const RobotBackendOptions& options)
    : options_(options),
      link_(LinkConfig(options)),
      paced_(&link_, 1.0, 20000),
      supervisor_(&paced_, options.model, options.limits, options.estop, {1, 1, 1, 1}),
      limiter_(options.max_trials_per_hour),
      gate_(options.model, RequireGaits(options), options.trial_limits),
      trace_(options.model, 20000) {
  const std::string where = options_.robot.host + ":" + std::to_string(options_.robot.port);
  // What the command line says is checked before the robot is contacted.
  if (options_.auto_confirm && !options_.emulator) {
    throw std::invalid_argument(
        "--auto-confirm needs --emulator (and a loopback robot address and an emulator's "
        "handshake): trials on a robot are confirmed by the operator");
  }
  if (options_.emulator && !IsLoopbackAddress(options_.robot.host)) {
    throw std::invalid_argument("--emulator: the robot address " + options_.robot.host +
                                " is not a loopback address (127.0.0.0/8)");
  }
  if (!options_.auto_confirm && !options_.confirm) {
    throw std::invalid_argument("robot backend: no operator confirmation and no --auto-confirm");
  }
  const control::Status st = link_.Init();
  if (!st.ok()) {
    throw std::runtime_error("robot backend: cannot reach the robot at " + where + ": " +
                             st.message);
  }
  if (options_.emulator && !link_.is_emulator()) {
    throw std::invalid_argument("--emulator: the robot at " + where +
                                " does not say it is an emulator in its handshake");
  }
  if (!options_.emulator && link_.is_emulator()) {
    spdlog::warn(
        "robot backend: the robot at {} says it is an emulator, but --emulator was not given: "
        "treated as a robot",
        where);
  }
  // The pacing and the supervisor need what the robot told us; the records are sized for the
  // longest trial the limits allow.
  const double period_us = link_.period() * 1e6;
  const auto cycles = static_cast<std::size_t>(
      std::lround((options_.trial_limits.max_duration_s + 1.0) / link_.period()));
  paced_ = robot::PacedRobot(&link_, link_.info().time_scale, cycles);
  supervisor_ = robot::SafetySupervisor(&paced_, options_.model, options_.limits, options_.estop,
                                        link_.info().torque_constant);
  trace_ = robot::TrialTrace(options_.model, cycles);
  spdlog::info("robot backend: connected to {} ({}), period {:.0f} us, time scale {}", where,
               emulator_confirmed() ? "emulator" : "robot", period_us, link_.info().time_scale);
}

bool RobotBackend::emulator_confirmed() const {
  return options_.emulator && IsLoopbackAddress(options_.robot.host) && link_.is_emulator();
}

std::string RobotBackend::Check(const pb::Task& task, Trial* trial) {
  // The worker's own trial limits first (they are narrower than the range table's), then the
  // check every backend makes: every number against the one range table, the task's own shape.
  if (std::string why = robot::TrialLimitsRefusal(options_.trial_limits, task); !why.empty()) {
    return why;
  }
  try {
    trial->checked = CheckTask(task, {});
  } catch (const std::exception& e) {
    return e.what();
  }
  const control::EpisodeParams& params = trial->checked.episode;
  if (task.has_scenario()) return "task.scenario is set: a robot trial has no scenario";
  trial->standing = params.start == pb::START_STANDING;
  if (!trial->standing && !emulator_confirmed()) {
    return "on the robot an episode must start standing (episode.start; an orbit start needs "
           "--emulator, a loopback robot address and an emulator's handshake)";
  }
  if (std::abs(params.control_period_s - link_.period()) > 1e-9) {
    return "episode.control_period_s " + std::to_string(params.control_period_s) +
           " is not the robot's period " + std::to_string(link_.period());
  }
  // The gate, run here: nothing the task says about it is taken on trust.
  trial->verdict = gate_.Check(task);
  if (!trial->verdict.passed) return trial->verdict.refusal;
  // The start pose.
  try {
    trial->start =
        trial->standing
            ? control::StandingStartState(control::PlanStandingStart(
                  options_.model, control::StandingStartGait(*options_.gaits, task.speed())))
            : control::InitialRobotState(options_.model, options_.gaits->ForSpeed(task.speed()), 0);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

void RobotBackend::WaitForTrialSlot() {
  auto now_s = [] { return static_cast<double>(robot::MonotonicNs()) * 1e-9; };
  for (double wait = limiter_.WaitBefore(now_s()); wait > 0.0;
       wait = limiter_.WaitBefore(now_s())) {
    spdlog::info("robot backend: {} trials in the last hour (cap {}); next trial in {:.0f} s",
                 limiter_.in_window(now_s()), options_.max_trials_per_hour, wait);
    std::this_thread::sleep_for(std::chrono::duration<double>(std::min(wait, 5.0)));
    if (options_.estop != nullptr && options_.estop->load()) break;
  }
}

std::string RobotBackend::ResetAndConfirm(const pb::Task& task, const Trial& trial) {
  if (options_.estop != nullptr && options_.estop->load()) return "emergency stop engaged";
  // Reset, then the operator.
  const control::Status rs = link_.RequestReset(robot::ResetFor(
      trial.start, trial.standing ? robot::ResetMode::kStanding : robot::ResetMode::kState));
  if (!rs.ok()) return std::string("reset: ") + rs.message;
  const std::string text = TrialPrompt(task, trial.verdict, trial.start, trial.standing);
  if (options_.auto_confirm) {
    spdlog::info("robot backend (auto-confirm, emulator): {}", text);
    robot::SleepUntilNs(robot::MonotonicNs() + 20000000);  // let the reset arrive
  } else if (!options_.confirm(text)) {
    return "the operator declined the trial";
  }
  return "";
}

pb::EpisodeResult RobotBackend::RunTrial(const pb::Task& task, const Trial& trial) {
  limiter_.Start(static_cast<double>(robot::MonotonicNs()) * 1e-9);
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
  const pb::EpisodeResult episode =
      control::RunEpisode(&supervisor_, options_.model, *options_.gaits, trial.checked.gains,
                          task.speed(), trial.checked.episode, hooks);
  if (trial_running_) trial_running_(false);
  return episode;
}

void RobotBackend::LogTrial(const pb::Task& task, const pb::EpisodeResult& episode) const {
  const robot::CycleTiming& t = paced_.timing();
  spdlog::info(
      "robot backend: trial {} {}: cost {:.4g}, {} steps, speed {:.3f} m/s; cycle start "
      "error median {:.1f} us p99 {:.1f} us max {:.1f} us, {} overruns; link: {} states, {} "
      "missed, {} malformed, {} stale, {} bad stamps, {} foreign, {} drain limits, {} sessions",
      task.task_id(), episode.aborted() ? "ABORTED (" + episode.abort_reason() + ")" : "done",
      episode.cost(), episode.steps(), episode.mean_speed(), t.Median() * 1e6,
      t.Percentile(99) * 1e6, t.Max() * 1e6, t.overruns, link_.stats().states, link_.stats().missed,
      link_.stats().malformed, link_.stats().stale, link_.stats().bad_stamps, link_.stats().foreign,
      link_.stats().drain_limits, link_.stats().sessions);
}

void RobotBackend::KeepTrace(const pb::Task& task, const pb::EpisodeResult& episode,
                             pb::Result* result) {
  const std::string end_reason = episode.aborted() ? "aborted: " + episode.abort_reason()
                                 : episode.fell()  ? "fell: " + episode.fall_reason()
                                                   : "completed";
  if (options_.max_trace_bytes > 0) {
    *result->mutable_trace() =
        trace_.Pack(supervisor_.events(), end_reason, options_.max_trace_bytes);
    const pb::RobotTrace& tr = result->trace();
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
      result->set_trace_file(stem + ".csv");
    } catch (const std::exception& e) {
      spdlog::error("robot backend: {}", e.what());
    }
  }
}

pb::Result RobotBackend::Evaluate(const pb::Task& task) {
  const auto wall_start = std::chrono::steady_clock::now();
  pb::Result result = UnscoredResult(task);
  auto finish = [&]() {
    result.set_wall_time(
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count());
    return result;
  };
  // A refused task: the robot is not touched.
  Trial trial;
  if (const std::string why = Check(task, &trial); !why.empty()) {
    spdlog::warn("robot backend: task {} refused: {}", task.task_id(), why);
    result.set_error("refused: " + why);
    return finish();
  }
  // An aborted trial: no cost, to be run again.
  auto aborted = [&](const std::string& why) {
    result.mutable_episode()->set_aborted(true);
    result.mutable_episode()->set_abort_reason(why);
    result.set_cost(std::numeric_limits<double>::infinity());
    return finish();
  };
  WaitForTrialSlot();
  if (const std::string why = ResetAndConfirm(task, trial); !why.empty()) return aborted(why);
  const pb::EpisodeResult episode = RunTrial(task, trial);
  *result.mutable_episode() = episode;
  LogTrial(task, episode);
  KeepTrace(task, episode, &result);
  if (episode.aborted()) return aborted(episode.abort_reason());
  result.set_cost(episode.cost());
  return finish();
}

}  // namespace ramone::worker

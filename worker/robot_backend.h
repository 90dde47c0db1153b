#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <string>

#include "control/gait_library.h"
#include "proto/episode.pb.h"
#include "proto/task.pb.h"
#include "sim/model_params.h"
#include "worker/backend.h"
#include "worker/robot/paced_robot.h"
#include "worker/robot/supervisor.h"
#include "worker/robot/trial_gate.h"
#include "worker/robot/trial_limiter.h"
#include "worker/robot/trial_limits.h"
#include "worker/robot/trial_trace.h"
#include "worker/robot/udp_robot.h"
#include "worker/task_check.h"

namespace ramone::worker {

struct RobotBackendOptions {
  robot::Endpoint robot;
  // The worker was told (--emulator) that it talks to the emulator. Its word alone is not
  // enough: the emulator's privileges (auto_confirm, an orbit start) need this, a loopback robot
  // address and the robot's handshake saying it is an emulator, all three (emulator_confirmed()).
  bool emulator = false;
  // Trials start without asking the operator. Refused (std::invalid_argument at construction)
  // unless the emulator is confirmed.
  bool auto_confirm = false;
  int max_trials_per_hour = 20;
  robot::SafetyLimits limits;
  // What a trial may be (speed, gains, duration, fall, stall and walking rules, the gate's
  // scenarios): the worker's own configuration; a task outside is refused, never clipped.
  robot::TrialLimits trial_limits;
  std::string trace_dir;  // a local copy of every trial's trace goes here (empty: none)
  // Every trial's trace goes back with its result (Result.trace), compressed to at most this
  // many bytes (robot::TrialTrace::Pack: every k-th row above it); 0: no trace in the result.
  std::size_t max_trace_bytes = std::size_t{8} << 20;
  sim::ModelParams model;
  std::shared_ptr<const control::GaitLibrary> gaits;
  const std::atomic<bool>* estop = nullptr;  // set by a signal handler or a key
  // Shows the operator the trial and the reset instructions; true to start the trial.
  std::function<bool(const std::string& instructions)> confirm;
  double connect_timeout_s = 2.0;
};

// Scores OBJECTIVE_EPISODE tasks on the physical robot (or its emulator) over the UDP link:
// the same controller, episode rules and cost as the simulation, at the robot's control period
// (1 ms on RAMone), paced on absolute deadlines (worker/robot/paced_robot.h) behind the safety
// supervisor (worker/robot/supervisor.h). Energy from the measured bus voltage and current,
// speed and distance from the planarizer.
//
// Every task is hostile until checked. Per task, in order (a refusal is logged and comes back
// as Result.error "refused: ...", cost +inf; the robot is not touched):
//   1. the worker's own trial limits (robot/trial_limits.h, options.trial_limits): speed,
//      gains, duration, stall time, fall rules (min hip height, max pitch) and walking rules;
//   2. the check every backend makes (worker/task_check.h's CheckTask, the simulation backend's
//      too): OBJECTIVE_EPISODE, every number against the range table, no co-design, the four
//      gains within their ranges, a resolved episode; and no task.scenario (a simulation's);
//   3. the episode must start standing (EpisodeConfig.start = START_STANDING), except against a
//      confirmed emulator, which may be placed on the gait's orbit (used by tests); its control
//      period must be the robot's;
//   4. the sim-gate, run again here (robot/trial_gate.h): the task's gate record must be passed
//      and for exactly this trial's speed, gains, start, episode, this worker's gait library and
//      model, and the worker's own simulation of it (nominal and held-out scenarios, the
//      coordinator's code) must pass; verdicts are cached per settings;
//   5. the trials-per-hour cap (waits until a trial may start, logging why);
//   6. the robot is asked to reset to the start pose and the operator to confirm with the
//      prompt (TrialPrompt: the trial, its limits and the gate's evidence; auto_confirm: a
//      confirmed emulator only);
//   7. the episode runs; a supervisor stop, a link loss, an e-stop or the operator declining
//      makes the result aborted (episode.aborted and abort_reason; cost +infinity,
//      never a score) for the coordinator to assign again.
// Each trial's trace and events (aborted trials included) travel back in Result.trace for the
// coordinator to write into its run directory, and with trace_dir are also written there as
// trial_<task>_<attempt>.csv and _events.csv.
class RobotBackend final : public Backend {
 public:
  // Connects to the robot (Init). Throws std::runtime_error when it does not answer,
  // std::invalid_argument for bad options: auto_confirm without emulator; emulator with a robot
  // address that is not loopback or a robot whose handshake does not say it is an emulator; no
  // gait library; max_trials_per_hour < 1; bad trial or safety limits.
  explicit RobotBackend(const RobotBackendOptions& options);

  pb::BackendKind kind() const override { return pb::BACKEND_ROBOT; }
  pb::Result Evaluate(const pb::Task& task) override;

  // The robot's handshake says it is an emulator (its word only).
  bool is_emulator() const { return link_.is_emulator(); }
  // options.emulator, a loopback robot address and the handshake's emulator flag.
  bool emulator_confirmed() const;
  const robot::TrialGate& gate() const { return gate_; }
  // Timing of the last trial's control loop.
  const robot::CycleTiming& last_timing() const { return paced_.timing(); }
  const robot::SafetySupervisor& supervisor() const { return supervisor_; }
  const robot::UdpRobot& link() const { return link_; }
  int trials() const { return trials_; }
  // Called with true just before a trial's control loop starts and false after it ended (the
  // operator console turns its key into the emergency stop meanwhile).
  void set_trial_running_hook(std::function<void(bool)> hook) { trial_running_ = std::move(hook); }

 private:
  // A task that passed every check: what its trial runs.
  struct Trial {
    CheckedTask checked;
    bool standing = true;  // a standing start (else the gait's orbit: a confirmed emulator)
    robot::GateVerdict verdict;
    sim::RobotState start;
  };
  // "" with *trial filled when the task may run (steps 1-4 above), else why it is refused.
  std::string Check(const pb::Task& task, Trial* trial);
  // Waits while the trials-per-hour cap is reached (step 5; an emergency stop ends the wait).
  void WaitForTrialSlot();
  // Asks the robot to reset to the start and the operator to confirm (step 6): "" when the trial
  // may start, else why it is aborted (an emergency stop, a failed reset, the operator).
  std::string ResetAndConfirm(const pb::Task& task, const Trial& trial);
  // Runs the trial's episode (step 7), recording its trace.
  pb::EpisodeResult RunTrial(const pb::Task& task, const Trial& trial);
  // The trial's log line: its result, cycle timing and link statistics.
  void LogTrial(const pb::Task& task, const pb::EpisodeResult& episode) const;
  // The trial's trace into *result (within max_trace_bytes) and into trace_dir.
  void KeepTrace(const pb::Task& task, const pb::EpisodeResult& episode, pb::Result* result);

  RobotBackendOptions options_;
  robot::UdpRobot link_;
  robot::PacedRobot paced_;
  robot::SafetySupervisor supervisor_;
  robot::TrialLimiter limiter_;
  robot::TrialGate gate_;
  robot::TrialTrace trace_;
  int trials_ = 0;
  std::function<void(bool)> trial_running_;
};

// Whether host is a dotted IPv4 loopback address (127.0.0.0/8).
bool IsLoopbackAddress(const std::string& host);

// What the operator reads before a trial: the task, its speed, gains, duration, fall and stall
// rules, the gate's evidence from the worker's own simulation (walking share, simulated CoT and
// speed) and how to place the robot in the start pose.
std::string TrialPrompt(const pb::Task& task, const robot::GateVerdict& gate,
                        const sim::RobotState& start, bool standing);

}  // namespace ramone::worker

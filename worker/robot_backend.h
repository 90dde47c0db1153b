#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <string>

#include "control/gait_library.h"
#include "proto/ramone.pb.h"
#include "worker/robot/paced_robot.h"
#include "worker/robot/supervisor.h"
#include "worker/robot/trial_limiter.h"
#include "worker/robot/trial_trace.h"
#include "worker/robot/udp_robot.h"
#include "sim/model_params.h"
#include "worker/backend.h"

namespace ramone::worker {

struct RobotBackendOptions {
  robot::Endpoint robot;
  // Trials start without asking the operator. Refused (std::invalid_argument at construction)
  // unless the robot says it is an emulator.
  bool auto_confirm = false;
  int max_trials_per_hour = 20;
  robot::SafetyLimits limits;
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
// Per task, in order:
//   1. the task is checked like the simulation backend's, and its sim-gate: task.sim_gate must
//      say the gains passed robust validation in simulation at this speed from standing
//      (passed, start = START_STANDING, the same speed and the same four gains exactly);
//      anything else is refused (Result.error "refused: ...", never run);
//   2. the episode must start standing (EpisodeConfig.start = START_STANDING), except against
//      an emulator, which may be placed on the gait's orbit (used by tests);
//   3. the trials-per-hour cap (waits until a trial may start, logging why);
//   4. the robot is asked to reset to the start pose and the operator to confirm with the
//      reset instructions (auto_confirm: against an emulator only);
//   5. the episode runs; a supervisor stop, a link loss, an e-stop or the operator declining
//      makes the result aborted (Result.aborted, episode.aborted and abort_reason; cost
//      +infinity, never a score) for the coordinator to assign again.
// Each trial's trace and events (aborted trials included) travel back in Result.trace for the
// coordinator to write into its run directory, and with trace_dir are also written there as
// trial_<task>_<attempt>.csv and _events.csv.
class RobotBackend final : public Backend {
 public:
  // Connects to the robot (Init). Throws std::runtime_error when it does not answer,
  // std::invalid_argument for bad options (auto_confirm against a robot, no gait library,
  // max_trials_per_hour < 1).
  explicit RobotBackend(const RobotBackendOptions& options);

  pb::BackendKind kind() const override { return pb::BACKEND_ROBOT; }
  pb::Result Evaluate(const pb::Task& task) override;

  bool is_emulator() const { return link_.is_emulator(); }
  // Timing of the last trial's control loop.
  const robot::CycleTiming& last_timing() const { return paced_.timing(); }
  const robot::SafetySupervisor& supervisor() const { return supervisor_; }
  const robot::UdpRobot& link() const { return link_; }
  int trials() const { return trials_; }
  // Called with true just before a trial's control loop starts and false after it ended (the
  // operator console turns its key into the emergency stop meanwhile).
  void set_trial_running_hook(std::function<void(bool)> hook) { trial_running_ = std::move(hook); }

 private:
  RobotBackendOptions options_;
  robot::UdpRobot link_;
  robot::PacedRobot paced_;
  robot::SafetySupervisor supervisor_;
  robot::TrialLimiter limiter_;
  robot::TrialTrace trace_;
  int trials_ = 0;
  std::function<void(bool)> trial_running_;
};

// "" when the task's sim-gate allows it on the robot, else why not.
std::string SimGateRefusal(const pb::Task& task);

}  // namespace ramone::worker

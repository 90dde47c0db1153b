#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "proto/checkpoint.pb.h"
#include "proto/episode.pb.h"
#include "proto/job.pb.h"
#include "proto/scenario.pb.h"
#include "proto/task.pb.h"

namespace ramone::coordinator {

// The robot stage's parts that are pure functions (the stage itself runs in Sweep::Run, after
// the last speed; docs/hardware.md):
//   1. the sim-gate: each speed's best gains in simulation exactly as the robot will run them
//      (start standing, 1 ms control period, duration_s): one nominal episode and
//      gate_scenarios episodes under the speed's held-out robustness scenarios;
//   2. when the gate passes, `trials` robot tasks carrying the gate record (Task.sim_gate),
//      which the DDS evaluator sends only to robot workers (and the robot worker refuses any
//      task without a passed gate for its speed and gains);
//   3. the table: simulated against measured CoT and speed error (results.json, the report).

// The robot stage's settings with defaults filled in; throws std::invalid_argument naming the
// field for a job that cannot have one (not the episode objective).
pb::RobotValidationConfig ResolveRobotValidation(const pb::RobotValidationConfig& config,
                                                 const pb::JobConfig& job);

// The episode of the gate and of the robot's trials, resolved as a Task carries it
// (control::ToTaskProto): the job's episode with start = START_STANDING, control_period_s =
// 0.001 (the robot's period) and duration_s.
pb::EpisodeConfig RobotEpisodeConfig(const pb::JobConfig& resolved);

// A task of the robot stage: the job's model and the robot episode, at `speed`, with the
// scenario (a gate episode) or the gate record (a robot trial) when given.
pb::Task RobotStageTask(const pb::JobConfig& resolved, std::uint64_t task_id, double speed,
                        const std::vector<double>& gains, const pb::Scenario* scenario,
                        const pb::SimGate* gate);

// What the gate of `gains` at `speed` runs (pb::SimGate without passed and evidence): the
// robot episode (RobotEpisodeConfig), the job's gait library hash and model, and its
// gate_scenarios held-out scenarios (the job's resolved robustness and seed) of which
// gate_min_walking must walk. Its scenarios and verdict: control::SimGateScenarios and
// control::DecideSimGate (control/sim_gate.h), which a robot worker runs again on the same
// settings before a trial (worker/robot/trial_gate.h).
pb::SimGate SimGateSettings(const pb::JobConfig& resolved, double speed,
                            const std::vector<double>& gains);

// Fills trials, trials_walking and the means over the walking trials (NaN when none walks).
void SummarizeTrials(const std::vector<pb::Result>& trials, pb::RobotStageResult* out);

}  // namespace ramone::coordinator

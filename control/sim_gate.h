#pragma once

#include <vector>

#include "proto/episode.pb.h"
#include "proto/job.pb.h"
#include "proto/scenario.pb.h"
#include "proto/task.pb.h"

namespace ramone::control {

// The sim-gate's pure parts, one code for both places that run a gate: the coordinator's robot
// stage (coordinator/robot_validation.h, which fills the settings from the job) and the robot
// worker's own run of a task's gate before a trial (worker/robot/trial_gate.h). Each speed's
// best gains run in simulation as the robot will run them (start standing, 1 ms control period):
// one nominal episode and settings.scenarios() held-out robustness scenarios.

// The gate's scenario episodes' conditions: settings.scenarios() validation scenarios drawn
// (DrawScenarios, control/scenario.h, generation 0 of ScenarioStream::kValidation) from
// settings.robustness() and settings.seed() at settings.speed() (none when 0).
std::vector<pb::Scenario> SimGateScenarios(const pb::SimGate& settings);

// The gate's verdict: `settings` with passed set when the nominal standing episode walks and at
// least min_walking of the scenario episodes walk (none: the nominal alone decides); evidence
// says what was run and what it came to (the walking share, the nominal's CoT and speed).
pb::SimGate DecideSimGate(const pb::SimGate& settings, const pb::EpisodeResult& nominal,
                          const pb::ScenarioSummary& scenarios);

// The same for a gate of the robot stage's settings rv at speed and gains alone (no episode,
// library, model or scenario settings recorded).
pb::SimGate DecideSimGate(const pb::RobotValidationConfig& rv, double speed,
                          const std::vector<double>& gains, const pb::EpisodeResult& nominal,
                          const pb::ScenarioSummary& scenarios);

}  // namespace ramone::control

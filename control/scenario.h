#pragma once

#include <cstdint>
#include <vector>

#include "proto/scenario.pb.h"
#include "proto/task.pb.h"

namespace ramone::control {

// Robust evaluation: the perturbed conditions ("scenarios") a candidate is scored under, drawn
// from the distributions of a job's RobustnessConfig, and what a set of them came to.

// Fills the defaults of unset fields and checks every value; throws wire::RangeError (a
// std::invalid_argument, proto/field_ranges.h) naming the field ("robustness.friction.min",
// ...; the coordinator's job config turns it into its ConfigError). Defaults:
//   scenarios 8; main body mass x[0.95, 1.05]; ground stiffness x e^[-ln 3, ln 3] and damping
//   x e^[-ln 2, ln 2]; friction [0.6, 1.0]; time steps {0.25, 0.5} ms; initial speed
//   x[0.85, 1.15]; initial pitch +-0.05 rad; a push in half the scenarios at t in [1, 5] s of
//   [0.05, 0.1] s and [3, 10] N either way; encoder noise std [0.0002, 0.001] rad and rate noise
//   [0.01, 0.05] rad/s; a one-step sensor delay in half the scenarios; 64 validation scenarios,
//   a 30 s nominal validation episode, the +-5 % sensitivity test on; the final selection off
//   (selection_scenarios unset), and with it on 8 selection_points. The reasoning is in
//   deploy/jobs/robust-sweep.textproto.
// selection_points without selection_scenarios > 0 is refused (it would do nothing).
// Ranges: the rows of RobustnessConfig in the one range table (proto/field_ranges.h; e.g.
// scenarios 1..256, time steps within the model's time step range); min <= max everywhere.
pb::RobustnessConfig ResolveRobustness(const pb::RobustnessConfig& config);

// Which set a scenario belongs to: the training sets (one per generation), the held-out
// validation set of a speed, or the final selection's set of a speed
// (RobustnessConfig.selection_scenarios). Each is its own stream of draws.
enum class ScenarioStream : std::uint64_t { kTraining = 1, kValidation = 2, kSelection = 3 };

// Scenario `index` of (seed, speed, generation, stream), a pure function of them: its own
// Rng (control/rng.h) is seeded by splitmix64-mixing the job seed, the stream, the speed's
// bits, the generation and the index, and draws, in this order, every perturbation of the
// resolved config (mass, stiffness, damping, friction, time step, initial speed, pitch, push
// yes/no, time, duration, force, sign, encoder noise, rate noise, delay yes/no, noise seed).
// Every candidate of a generation gets the same scenarios (common random numbers); the next
// generation gets fresh ones. The validation and selection sets use generation 0 of their
// streams.
pb::Scenario DrawScenario(const pb::RobustnessConfig& resolved, std::uint64_t seed, double speed,
                          std::int64_t generation, int index, ScenarioStream stream);

// The M scenarios 0..M-1 of a generation (or the validation set with count =
// validation_scenarios).
std::vector<pb::Scenario> DrawScenarios(const pb::RobustnessConfig& resolved, std::uint64_t seed,
                                        double speed, std::int64_t generation, int count,
                                        ScenarioStream stream);

// What a set of scenario results of one gain vector came to: counts, the mean cost (a result
// with an error counts +inf, so its mean is +inf), CoT and |speed error| mean and 90th
// percentile (linear interpolation between order statistics) over the walking scenarios (NaN
// when none walks), scuffs and steps summed.
pb::ScenarioSummary Summarize(const std::vector<pb::Result>& results);

// The order of stage bests under robust evaluation: the higher walking fraction wins, then
// the lower mean cost.
bool BetterSummary(const pb::ScenarioSummary& a, const pb::ScenarioSummary& b);

}  // namespace ramone::control

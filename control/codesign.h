#pragma once

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "control/episode_params.h"
#include "control/gains.h"
#include "proto/gait.pb.h"
#include "proto/job.pb.h"
#include "sim/simulation.h"

namespace ramone::control {

// Co-design of the gait and the gains (pb::CodesignConfig, docs/codesign.md).
//
// A co-design point is x = [k_fc, k_fp, k_hip, k_knee, c_1, ..., c_k]: the four gains followed by
// one positive scale per named parameter of pb::GaitDesign. The candidate's design is the base
// design (the library gait's at the speed) with field p_j multiplied by c_j; the other fields
// keep the base's values, so x = [K, 1, ..., 1] is the library's design with gains K. Scales
// multiply signed values as they are (a pitch of -0.26 rad scaled by 1.1 leans 10 % further
// forward, a stance knee of -0.4 rad by 1.1 bends 10 % more), so every coordinate is positive and
// the job's log transform and its +-5 % sensitivity mean the same for gains and design.

// The parameters' pb::GaitDesign field numbers (1..10) in order; throws std::invalid_argument
// naming "codesign.parameters[i]" for a name that is not a GaitDesign field, one given twice, or
// for no names.
std::vector<int> CodesignFields(const pb::CodesignConfig& config);

// Whether a searched pb::GaitDesign field scales a part of the episode's start push that the
// episode must switch on (the pb::EpisodeConfig field of the same name > 0): start_push,
// start_lean and step_recovery. (start_push_phase has a default, 0.5, to scale.)
bool ScalesAnEpisodeSwitch(std::string_view design_field);

// The base design with its named fields scaled. start_push, start_push_phase, start_lean and
// step_recovery, which a library's design leaves at 0 (the episode's), scale the episode's push
// (`episode_push`, the task's EpisodeParams::start_push) when the base's is 0: so a co-design
// that searches them starts at the job's start push and the gait carries its own
// (pb.Gait.start_push, start_lean, step_recovery). Throws std::invalid_argument unless `scales`
// has one finite, positive value per parameter, and when a ScalesAnEpisodeSwitch field is
// searched with the episode's off.
pb::GaitDesign ScaledDesign(const pb::GaitDesign& base, const pb::CodesignConfig& config,
                            std::span<const double> scales, const StartPush& episode_push);

// The gait a co-design point stands for at `speed` on `sim`'s model (the nominal model: the gait
// is a property of the point, not of a scenario): control::DesignGait of the design, then one
// nominal episode of it with `gains` from its constructed initial state (OrbitParams(params));
// the state at the touchdown that begins step 5 becomes its initial state, so the gait starts on
// its own orbit (the constructed state when that episode does not get there). design_cost,
// design_cot and design_mean_speed are that episode's. Deterministic. Throws
// std::invalid_argument when the design cannot be built (DesignGait's errors).
pb::Gait CodesignGait(sim::Simulation* sim, const pb::GaitDesign& design, const Gains& gains,
                      double speed, const EpisodeParams& params);

// The episode that finds a gait's orbit: `params` started on the orbit, 7 s long.
EpisodeParams OrbitParams(const EpisodeParams& params);

}  // namespace ramone::control

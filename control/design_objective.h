#pragma once

#include <optional>

#include "control/disturbance.h"
#include "control/episode_params.h"
#include "control/gains.h"
#include "control/gait_library.h"
#include "proto/episode.pb.h"
#include "proto/job.pb.h"
#include "sim/simulation.h"
#include "sim/state.h"

namespace ramone::control {

// How a designed gait is scored (pb::GaitDesignConfig resolved): one episode of the gait with
// `gains`, scored
//   score = episode cost + not_walking_penalty  (the episode is not walking)
//           + clearance_penalty * max(0, min_clearance - c)
// with c the lowest over the steps, from the third step on, of each step's peak swing-foot
// clearance (foot centre height minus foot radius). A swing foot that barely leaves the ground
// walks in simulation and scuffs on a real floor; the penalty keeps the designs off that edge.
struct DesignScoring {
  Gains gains;
  double not_walking_penalty = 50.0;
  double min_clearance = 0.025;       // m
  double clearance_penalty = 1000.0;  // per metre short
  // Also run the episode from standing (params with start START_STANDING and a 1 ms control period)
  // and add its score: cost + not_walking_penalty when it does not walk (its clearance is not
  // scored). With a library, the standing episode is the library's (its start-up gait and speed
  // ramp, control/standing_start.h) with the candidate in place of the library's gait at the
  // speed: what the robot stage runs once the gait is in the library.
  bool from_standing = false;
};
// From a resolved pb::GaitDesignConfig; throws std::invalid_argument naming the field when a
// field is missing or out of range (four finite gains >= 0, penalties finite and >= 0).
DesignScoring ScoringFromProto(const pb::GaitDesignConfig& config);

struct DesignScore {
  pb::EpisodeResult episode;
  double score = 0.0;
  double clearance = 0.0;  // m, c above (1 m when fewer than three steps were taken)
  // The robot's state at the touchdown that begins step 5 and the new stance leg, when the
  // caller asked for it and the episode got there.
  std::optional<sim::RobotState> periodic;
  int periodic_leg = -1;
  std::optional<pb::EpisodeResult> standing;  // the episode from standing (from_standing)
};

// Runs `gait` (already validated) for params on `sim` under `disturbance` and scores it (and,
// with from_standing, runs and scores it from standing as well).
// With want_periodic, records DesignScore::periodic. A fall is a result; never throws for a bad
// gait's episode.
DesignScore ScoreGait(sim::Simulation* sim, const Gait& gait, double speed,
                      const EpisodeParams& params, const Disturbance& disturbance,
                      const DesignScoring& scoring, bool want_periodic = false,
                      const GaitLibrary* library = nullptr);

// `library` with `gait` in place of its gait at exactly gait.speed (added when it has none).
GaitLibrary WithGait(const GaitLibrary& library, const Gait& gait);

}  // namespace ramone::control

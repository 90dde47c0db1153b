#pragma once

#include <optional>

#include "control/disturbance.h"
#include "control/episode_params.h"
#include "control/gains.h"
#include "control/gait_library.h"
#include "proto/ramone.pb.h"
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
};

// Runs `gait` (already validated) for params on `sim` under `disturbance` and scores it.
// With want_periodic, records DesignScore::periodic. A fall is a result; never throws for a bad
// gait's episode.
DesignScore ScoreGait(sim::Simulation* sim, const Gait& gait, double speed,
                      const EpisodeParams& params, const Disturbance& disturbance,
                      const DesignScoring& scoring, bool want_periodic = false);

}  // namespace ramone::control

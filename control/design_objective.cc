#include "control/design_objective.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "control/episode.h"

namespace ramone::control {
namespace {

void CheckPenalty(bool set, double v, const char* field) {
  if (!set || !std::isfinite(v) || v < 0.0) {
    throw std::invalid_argument(std::string("gait_design.") + field +
                                " must be set, finite and >= 0");
  }
}

// Per-step peak swing-foot clearance and the state at the fourth touchdown.
struct Capture {
  const sim::Simulation* sim;
  bool want_periodic;
  double foot_radius;
  double peak = 0.0;         // this step's highest swing-foot clearance
  double lowest_peak = 1.0;  // lowest of the steps' peaks, from the third step on
  std::optional<sim::RobotState> periodic;
  int periodic_leg = -1;
};

void OnTouchdown(void* user, const Sensors&, int steps, int leg) {
  auto* c = static_cast<Capture*>(user);
  if (steps >= 3) c->lowest_peak = std::min(c->lowest_peak, c->peak);
  c->peak = 0.0;
  if (steps == 4 && c->want_periodic) {
    c->periodic = c->sim->state();
    c->periodic_leg = leg;
  }
}

// Reads the swing foot's height; leaves the commands as the controller wrote them.
void WatchSwingFoot(void* user, const Sensors& s, int stance, sim::ActuatorArray*) {
  auto* c = static_cast<Capture*>(user);
  c->peak = std::max(c->peak, s.foot[1 - stance].y - c->foot_radius);
}

}  // namespace

DesignScoring ScoringFromProto(const pb::GaitDesignConfig& config) {
  if (config.gains_size() != kGainCount) {
    throw std::invalid_argument("gait_design.gains must hold the four gains");
  }
  DesignScoring s;
  s.gains = GainsFromValues(std::span<const double>(config.gains().data(), config.gains_size()));
  ValidateGains(s.gains);
  CheckPenalty(config.has_not_walking_penalty(), config.not_walking_penalty(),
               "not_walking_penalty");
  CheckPenalty(config.has_min_clearance_m(), config.min_clearance_m(), "min_clearance_m");
  CheckPenalty(config.has_clearance_penalty(), config.clearance_penalty(), "clearance_penalty");
  s.not_walking_penalty = config.not_walking_penalty();
  s.min_clearance = config.min_clearance_m();
  s.clearance_penalty = config.clearance_penalty();
  s.from_standing = config.from_standing();
  return s;
}

GaitLibrary WithGait(const GaitLibrary& library, const Gait& gait) {
  pb::GaitLibrary p = library.proto();
  bool replaced = false;
  for (pb::Gait& g : *p.mutable_gaits()) {
    if (std::abs(g.speed() - gait.speed) < 1e-9) {
      g = gait.proto;
      replaced = true;
    }
  }
  if (!replaced) *p.add_gaits() = gait.proto;
  return GaitLibrary(p);
}

DesignScore ScoreGait(sim::Simulation* sim, const Gait& gait, double speed,
                      const EpisodeParams& params, const Disturbance& disturbance,
                      const DesignScoring& scoring, bool want_periodic,
                      const GaitLibrary* library) {
  Capture capture{sim, want_periodic, sim->params().foot_radius, 0.0, 1.0, std::nullopt, -1};
  EpisodeHooks hooks;
  hooks.user = &capture;
  hooks.on_touchdown = OnTouchdown;
  hooks.override_commands = WatchSwingFoot;
  DesignScore out;
  out.episode = RunEpisode(sim, gait, scoring.gains, speed, params, disturbance, hooks);
  out.clearance = capture.lowest_peak;
  out.score = out.episode.cost() + (out.episode.walking() ? 0.0 : scoring.not_walking_penalty) +
              scoring.clearance_penalty * std::max(0.0, scoring.min_clearance - out.clearance);
  out.periodic = capture.periodic;
  out.periodic_leg = capture.periodic_leg;
  if (scoring.from_standing) {
    EpisodeParams standing = params;
    standing.start = pb::START_STANDING;
    standing.control_period_s = 0.001;
    if (library) {
      out.standing =
          RunEpisode(sim, WithGait(*library, gait), scoring.gains, speed, standing, disturbance);
    } else {
      out.standing = RunEpisode(sim, gait, scoring.gains, speed, standing, disturbance);
    }
    out.score +=
        out.standing->cost() + (out.standing->walking() ? 0.0 : scoring.not_walking_penalty);
  }
  return out;
}

}  // namespace ramone::control

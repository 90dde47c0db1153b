#include "control/episode.h"

#include <chrono>
#include <cmath>

namespace ramone::control {
namespace {

bool Finite(const sim::Sensors& s) {
  return std::isfinite(s.q.x) && std::isfinite(s.q.y) && std::isfinite(s.q.pitch);
}

}  // namespace

pb::EpisodeResult RunEpisode(sim::Simulation* sim, const Gait& gait, const Gains& gains,
                             double desired_speed, const EpisodeParams& params,
                             const EpisodeHooks& hooks) {
  const auto wall_start = std::chrono::steady_clock::now();
  const sim::ModelParams& model = sim->params();
  sim->Reset(InitialRobotState(model, gait, 0));
  HzdController controller(model, gait, gains, desired_speed);
  controller.Reset(sim->sensors(), 0);

  EpisodeLog log;
  log.Start(0.0, sim->sensors().q.x, 0);
  double last_x = sim->sensors().q.x, last_energy = 0.0, last_time = 0.0;
  const long steps = std::lround(params.duration_s / model.time_step);
  sim::ActuatorArray u{};
  sim::StepReport report;
  for (long n = 0; n < steps; ++n) {
    const sim::Sensors& before = sim->sensors();
    if (controller.Update(before, &u)) {
      log.Touchdown(static_cast<double>(n) * model.time_step, before.q.x, controller.stance_leg());
      if (hooks.on_touchdown)
        hooks.on_touchdown(hooks.user, *sim, log.steps(), controller.stance_leg());
    }
    if (hooks.override_commands) {
      hooks.override_commands(hooks.user, before, controller.stance_leg(), &u);
    }
    report = sim->Step(u);
    const sim::Sensors& s = sim->sensors();
    const double t = static_cast<double>(n + 1) * model.time_step;  // exact step multiples
    if (hooks.trace && (n % hooks.trace_every == 0 || n + 1 == steps)) {
      hooks.trace->Write(*sim, report);
    }
    // Falls, in order of precedence; a non-finite state keeps the last finite figures.
    if (report.non_finite || !Finite(s)) {
      log.Fall(t, FallReason::kNonFinite);
      last_time = t;
      break;
    }
    last_x = s.q.x;
    last_energy = sim->energy();
    last_time = t;
    if (report.illegal_contact) {
      log.Fall(t, FallReason::kIllegalContact);
    } else if (s.q.y < params.min_hip_height_m) {
      log.Fall(t, FallReason::kLowBody);
    } else if (std::abs(s.q.pitch) > params.max_pitch_rad) {
      log.Fall(t, FallReason::kPitch);
    } else if (t - log.last_touchdown_time() >= params.stall_time_s) {
      log.Fall(t, FallReason::kStall);
    }
    if (log.fell()) break;
  }
  log.End(last_time, last_x, last_energy);

  pb::EpisodeResult result = Score(log, params, desired_speed, model.total_mass(), model.gravity);
  result.set_wall_time(
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count());
  return result;
}

}  // namespace ramone::control

#include "control/episode.h"

#include <chrono>
#include <cmath>

namespace ramone::control {
namespace {

bool Finite(const sim::Sensors& s) {
  return std::isfinite(s.q.x) && std::isfinite(s.q.y) && std::isfinite(s.q.pitch);
}

// Swing-foot scuffs, at most one per step (see episode.h). Fed once per control step with the
// true contact of the swing foot, the controller's phase and whether it just took a touchdown.
class ScuffCounter {
 public:
  explicit ScuffCounter(double touchdown_phase) : touchdown_phase_(touchdown_phase) {}

  void Update(bool touchdown, bool swing_touching, double phase, double h) {
    if (touchdown) {
      // The step ended: a swing foot that never lifted off was dragged through it.
      if (scuffed_ || !lifted_) ++scuffs_;
      lifted_ = scuffed_ = open_ = false;
      off_time_ = 0.0;
      return;
    }
    if (!swing_touching) {
      off_time_ += h;
      if (off_time_ >= kLiftOffTime) lifted_ = true;
      if (open_) scuffed_ = true;  // touched at s >= touchdown phase and left: not a touchdown
      open_ = false;
      return;
    }
    off_time_ = 0.0;
    if (!lifted_ || scuffed_ || open_) return;
    if (phase < touchdown_phase_) {
      scuffed_ = true;  // too early in the step to be its touchdown
    } else {
      open_ = true;  // the touchdown, unless the foot leaves the ground again first
    }
  }

  // Scuffs so far, the unfinished step's included.
  int scuffs() const { return scuffs_ + (scuffed_ ? 1 : 0); }

 private:
  static constexpr double kLiftOffTime = 0.01;  // s off the ground before the foot counts lifted
  double touchdown_phase_;
  bool lifted_ = false, scuffed_ = false, open_ = false;
  double off_time_ = 0.0;
  int scuffs_ = 0;
};

}  // namespace

pb::EpisodeResult RunEpisode(sim::Simulation* sim, const Gait& gait, const Gains& gains,
                             double desired_speed, const EpisodeParams& params,
                             const EpisodeHooks& hooks) {
  return RunEpisode(sim, gait, gains, desired_speed, params, Disturbance{}, hooks);
}

pb::EpisodeResult RunEpisode(sim::Simulation* sim, const Gait& gait, const Gains& gains,
                             double desired_speed, const EpisodeParams& params,
                             const Disturbance& disturbance, const EpisodeHooks& hooks) {
  const auto wall_start = std::chrono::steady_clock::now();
  const sim::ModelParams& model = sim->params();
  sim->Reset(PerturbInitialState(InitialRobotState(model, gait, 0), disturbance));
  HzdController controller(model, gait, gains, desired_speed);
  SensorLayer sensors(model, disturbance);
  controller.Reset(sensors.Read(sim->sensors()), 0);
  const double touchdown_phase = ControllerParams{}.touchdown_phase;
  const bool pushes = disturbance.pushes();
  const double push_end = disturbance.push_time + disturbance.push_duration;
  ScuffCounter scuffs(touchdown_phase);

  EpisodeLog log;
  log.Start(0.0, sim->sensors().q.x, 0);
  double last_x = sim->sensors().q.x, last_energy = 0.0, last_time = 0.0;
  const long steps = std::lround(params.duration_s / model.time_step);
  sim::ActuatorArray u{};
  sim::StepReport report;
  for (long n = 0; n < steps; ++n) {
    const sim::Sensors& before = sim->sensors();
    const bool touchdown = controller.Update(sensors.Read(before), &u);
    if (touchdown) {
      log.Touchdown(static_cast<double>(n) * model.time_step, before.q.x, controller.stance_leg());
      if (hooks.on_touchdown)
        hooks.on_touchdown(hooks.user, *sim, log.steps(), controller.stance_leg());
    }
    scuffs.Update(touchdown, before.contact[1 - controller.stance_leg()].touching,
                  controller.phase(), model.time_step);
    if (pushes) {
      const double t = static_cast<double>(n) * model.time_step;
      sim->SetExternalForce(t >= disturbance.push_time && t < push_end ? disturbance.push_force
                                                                       : 0.0);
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
  result.set_scuffs(scuffs.scuffs());
  result.set_wall_time(
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count());
  return result;
}

}  // namespace ramone::control

#include "control/episode.h"

#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>

#include "control/episode_log.h"
#include "control/fall_reason.h"
#include "control/score.h"
#include "control/sim_robot.h"
#include "control/standing_start.h"
#include "proto/field_ranges.h"

namespace ramone::control {
namespace {

bool Finite(const Sensors& s) {
  return std::isfinite(s.q.x) && std::isfinite(s.q.y) && std::isfinite(s.q.pitch);
}

double Seconds(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// The simulation overload's trace: the user's after_step, then a trace row.
struct Tracing {
  const EpisodeHooks* user;
  SimRobot* robot;
  static void AfterStep(void* self, const Sensors& s, long n, bool last) {
    auto* t = static_cast<Tracing*>(self);
    if (t->user->after_step) t->user->after_step(t->user->user, s, n, last);
    if (n % t->user->trace_every == 0 || last) {
      t->user->trace->Write(*t->robot->sim(), t->robot->last_report());
    }
  }
  static void Override(void* self, const Sensors& s, int leg, sim::ActuatorArray* u) {
    auto* t = static_cast<Tracing*>(self);
    t->user->override_commands(t->user->user, s, leg, u);
  }
  static void Touchdown(void* self, const Sensors& s, int steps, int leg) {
    auto* t = static_cast<Tracing*>(self);
    t->user->on_touchdown(t->user->user, s, steps, leg);
  }
};

// Swing-foot scuffs, at most one per step (see episode.h). Fed once per control period with
// the swing foot's contact, the controller's phase and whether it just took a touchdown.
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

// The gait a standing start's plan is made for: with a library, StandingStartGait (a slower
// gait above the direct start's speeds), else the episode's own.
const Gait& StartGait(const Gait& gait, const GaitLibrary* library, double desired_speed,
                      const EpisodeParams& params) {
  if (library == nullptr || params.start != pb::START_STANDING) return gait;
  return StandingStartSpeed(desired_speed) < desired_speed
             ? StandingStartGait(*library, desired_speed)
             : gait;
}

// An aborted trial's result: motors off, no cost, abort_reason naming the call and the status.
pb::EpisodeResult Aborted(RobotInterface* robot, const char* call, const Status& status,
                          double sim_time, int steps,
                          std::chrono::steady_clock::time_point wall_start) {
  robot->Disable();
  pb::EpisodeResult r;
  r.set_aborted(true);
  r.set_abort_reason(std::string(call) + ": " + std::string(StatusCodeName(status.code)) +
                     (*status.message ? std::string(": ") + status.message : std::string()));
  r.set_cost(std::numeric_limits<double>::infinity());
  r.set_sim_time(sim_time);
  r.set_steps(steps);
  r.set_wall_time(Seconds(wall_start));
  return r;
}

// The fall a finite reading at episode time t shows, in order of precedence, or kNone.
FallReason FallOf(const Sensors& s, double t, double last_touchdown_time,
                  const EpisodeParams& params) {
  if (s.illegal_contact) return FallReason::kIllegalContact;
  if (s.q.y < params.min_hip_height_m) return FallReason::kLowBody;
  if (std::abs(s.q.pitch) > params.max_pitch_rad) return FallReason::kPitch;
  if (t - last_touchdown_time >= params.stall_time_s) return FallReason::kStall;
  return FallReason::kNone;
}

// The episode's controllers: a standing start's start-up phase first, then the walking
// controller from its hand-over; above the direct start's speeds on a slower gait, then the
// speed ramp (standing_start.h). Without a standing start, the walking controller alone. With
// params.restart_max_speed, a walk that rolls back in double support gets a start-up phase
// again, planned from where it stands (PlanRestart).
class EpisodeControllers {
 public:
  EpisodeControllers(const sim::ModelParams& model, const Gait& gait, const GaitLibrary* library,
                     const Gains& gains, double desired_speed, const EpisodeParams& params,
                     const Sensors& s)
      : model_(model),
        gains_(gains),
        restart_max_speed_(params.restart_max_speed),
        gait_(gait),
        library_(library),
        desired_speed_(desired_speed),
        start_gait_(StartGait(gait, library, desired_speed, params)),
        ramp_speed_(&start_gait_ == &gait ? desired_speed : StandingStartSpeed(desired_speed)),
        walking_(model, start_gait_, gains, ramp_speed_,
                 {.start_push =
                      WithGaitStartPush(params.start_push, {.gain = start_gait_.start_push,
                                                            .phase = start_gait_.start_push_phase,
                                                            .lean = start_gait_.start_lean,
                                                            .recovery = start_gait_.step_recovery}),
                  .foot_placement = params.foot_placement,
                  .foot_placement_max_speed = params.foot_placement_max_speed}) {
    walking_.Reset(s, 0);
    if (params.start == pb::START_STANDING) {
      startup_.emplace(model, PlanStandingStart(model, start_gait_), gains);
    }
  }

  // Commands for the sensors s at episode time t; true when the walking controller took a
  // touchdown.
  bool Update(const Sensors& s, double t, sim::ActuatorArray* u) {
    if (startup_ && startup_->Update(s, t, u)) {
      const StandingStartPlan& plan = startup_->plan();
      walking_.Reset(s, plan.lead_leg, plan.p_td);
      startup_.reset();
      if (restarts_ == 0) Ramp();  // a restart continues the ramp where it was
    }
    if (startup_) return false;
    const bool touchdown = walking_.Update(s, u);
    if (touchdown) {
      Ramp();
    } else if (RolledBack(s)) {
      Restart(s, t);
    }
    return touchdown;
  }

  bool starting() const { return startup_.has_value(); }
  const HzdController& walking() const { return walking_; }
  int restarts() const { return restarts_; }

 private:
  // Both feet on the ground, the hip moving back and the swing foot behind it: the step rolled
  // back over its stance foot before its touchdown, and the walking controller, which waits for
  // the swing foot to land ahead, would stand there until the stall.
  bool RolledBack(const Sensors& s) const {
    if (!(walking_.desired_speed() <= restart_max_speed_)) return false;
    const int st = walking_.stance_leg(), sw = 1 - st;
    return s.contact[st] && s.contact[sw] && s.q_dot.x < 0.0 && s.foot[sw].x < s.q.x;
  }

  // The standing start's push again from here; none when the plan cannot be made (the hip too
  // close to the hand-over or a foot out of reach): the walk goes on as it was.
  void Restart(const Sensors& s, double t) {
    const int st = walking_.stance_leg();
    std::optional<StandingStartPlan> plan =
        PlanRestart(model_, walking_.gait(), st, s.foot[st].x, s.foot[1 - st].x, s.q.x, t);
    if (!plan) return;
    startup_.emplace(model_, *plan, gains_);
    ++restarts_;
  }

  // The ramp's next step, from the next touchdown on.
  void Ramp() {
    if (ramp_speed_ >= desired_speed_) return;
    ramp_speed_ = NextRampSpeed(ramp_speed_, desired_speed_);
    walking_.SetGaitAtNextTouchdown(
        ramp_speed_ >= desired_speed_ ? gait_ : library_->ForSpeed(ramp_speed_), ramp_speed_);
  }

  const sim::ModelParams& model_;
  Gains gains_;
  double restart_max_speed_;
  int restarts_ = 0;
  const Gait& gait_;
  const GaitLibrary* library_;
  double desired_speed_;
  const Gait& start_gait_;
  double ramp_speed_;
  HzdController walking_;
  std::optional<StartupController> startup_;
};

pb::EpisodeResult RunEpisodeOn(RobotInterface* robot, const sim::ModelParams& model,
                               const Gait& gait, const GaitLibrary* library, const Gains& gains,
                               double desired_speed, const EpisodeParams& params,
                               const EpisodeHooks& hooks) {
  if (hooks.trace != nullptr) {
    throw std::invalid_argument("RunEpisode: hooks.trace needs the simulation overload");
  }
  const auto wall_start = std::chrono::steady_clock::now();
  EpisodeLog log;
  long n = 0;
  double t_read = 0.0;  // episode time of the latest reading (a free-running robot)
  const double h = robot->period();
  auto abort = [&](const char* call, const Status& status) {
    return Aborted(robot, call, status, robot->free_running() ? t_read : static_cast<double>(n) * h,
                   log.steps(), wall_start);
  };

  Status status = robot->Enable();
  if (!status.ok()) return abort("Enable", status);
  Sensors s;
  status = robot->Read(&s);
  if (!status.ok()) return abort("Read", status);
  EpisodeControllers controllers(model, gait, library, gains, desired_speed, params, s);

  log.Start(0.0, s.q.x, 0);
  double last_x = s.q.x, energy = 0.0, last_energy = 0.0, last_time = 0.0;
  const long steps = std::lround(params.duration_s / h);
  // A free-running robot's clock is the episode's: times and the energy's dt come from the
  // readings (a late cycle does not stretch the robot's time); the model's is exact periods.
  const bool measured = robot->free_running();
  const double t0 = s.time;
  Commands command;
  ScuffCounter scuffs(ControllerParams{}.touchdown_phase);
  for (n = 0; measured || n < steps; ++n) {
    const double t_now = measured ? t_read : static_cast<double>(n) * h;
    const bool touchdown = controllers.Update(s, t_now, &command.torque);
    const HzdController& walking = controllers.walking();
    if (touchdown) {
      log.Touchdown(t_now, s.q.x, walking.stance_leg());
      if (hooks.on_touchdown) hooks.on_touchdown(hooks.user, s, log.steps(), walking.stance_leg());
    }
    if (!controllers.starting()) {
      scuffs.Update(touchdown, s.contact[1 - walking.stance_leg()], walking.phase(), h);
    }
    if (hooks.override_commands) {
      hooks.override_commands(hooks.user, s, walking.stance_leg(), &command.torque);
    }
    status = robot->Write(command);
    if (!status.ok()) return abort("Write", status);
    status = robot->Read(&s);
    if (!status.ok()) return abort("Read", status);
    const double t = measured ? s.time - t0 : static_cast<double>(n + 1) * h;  // exact multiples
    const double dt = measured ? t - t_read : h;
    t_read = t;
    energy += (s.electrical_power > 0.0 ? s.electrical_power : 0.0) * dt;
    const bool last = measured ? t >= params.duration_s - 0.5 * h : n + 1 == steps;
    if (hooks.after_step) hooks.after_step(hooks.user, s, n, last);
    // Falls; a non-finite state keeps the last finite figures.
    if (s.non_finite || !Finite(s)) {
      log.Fall(t, FallReason::kNonFinite);
      last_time = t;
      break;
    }
    last_x = s.q.x;
    last_energy = energy;
    last_time = t;
    if (const FallReason fall = FallOf(s, t, log.last_touchdown_time(), params);
        fall != FallReason::kNone) {
      log.Fall(t, fall);
    }
    if (log.fell() || (measured && last)) break;
  }
  robot->Disable();
  log.End(last_time, last_x, last_energy);

  pb::EpisodeResult result = Score(log, params, desired_speed, model.total_mass(), model.gravity);
  result.set_scuffs(scuffs.scuffs());
  result.set_restarts(controllers.restarts());
  result.set_wall_time(Seconds(wall_start));
  return result;
}

pb::EpisodeResult RunSimEpisode(sim::Simulation* sim, const Gait& gait, const GaitLibrary* library,
                                const Gains& gains, double desired_speed,
                                const EpisodeParams& params, const Disturbance& disturbance,
                                const EpisodeHooks& hooks) {
  const sim::ModelParams& model = sim->params();
  int steps_per_period = 1;
  wire::CheckControlPeriod(params.control_period_s, model.time_step, "episode.control_period_s");
  if (params.control_period_s > 0.0) {
    steps_per_period = static_cast<int>(std::lround(params.control_period_s / model.time_step));
  }
  sim->Reset(params.start == pb::START_STANDING
                 ? StandingStartState(
                       PlanStandingStart(model, StartGait(gait, library, desired_speed, params)))
                 : PerturbInitialState(InitialRobotState(model, gait, 0), disturbance));
  SimRobot sim_robot(sim, steps_per_period);
  sim_robot.Init();
  DisturbedRobot disturbed(&sim_robot, sim, model, disturbance);
  const bool plain = disturbance.nominal_sensors() && !disturbance.pushes();
  RobotInterface* robot = plain ? static_cast<RobotInterface*>(&sim_robot) : &disturbed;
  if (hooks.trace == nullptr) {
    return RunEpisodeOn(robot, model, gait, library, gains, desired_speed, params, hooks);
  }
  Tracing tracing{&hooks, &sim_robot};
  EpisodeHooks inner;
  inner.user = &tracing;
  inner.after_step = &Tracing::AfterStep;
  if (hooks.override_commands) inner.override_commands = &Tracing::Override;
  if (hooks.on_touchdown) inner.on_touchdown = &Tracing::Touchdown;
  return RunEpisodeOn(robot, model, gait, library, gains, desired_speed, params, inner);
}

}  // namespace

pb::EpisodeResult RunEpisode(RobotInterface* robot, const sim::ModelParams& model, const Gait& gait,
                             const Gains& gains, double desired_speed, const EpisodeParams& params,
                             const EpisodeHooks& hooks) {
  return RunEpisodeOn(robot, model, gait, nullptr, gains, desired_speed, params, hooks);
}

pb::EpisodeResult RunEpisode(RobotInterface* robot, const sim::ModelParams& model,
                             const GaitLibrary& library, const Gains& gains, double desired_speed,
                             const EpisodeParams& params, const EpisodeHooks& hooks) {
  return RunEpisodeOn(robot, model, library.ForSpeed(desired_speed), &library, gains, desired_speed,
                      params, hooks);
}

pb::EpisodeResult RunEpisode(sim::Simulation* sim, const Gait& gait, const Gains& gains,
                             double desired_speed, const EpisodeParams& params,
                             const EpisodeHooks& hooks) {
  return RunSimEpisode(sim, gait, nullptr, gains, desired_speed, params, Disturbance{}, hooks);
}

pb::EpisodeResult RunEpisode(sim::Simulation* sim, const Gait& gait, const Gains& gains,
                             double desired_speed, const EpisodeParams& params,
                             const Disturbance& disturbance, const EpisodeHooks& hooks) {
  return RunSimEpisode(sim, gait, nullptr, gains, desired_speed, params, disturbance, hooks);
}

pb::EpisodeResult RunEpisode(sim::Simulation* sim, const GaitLibrary& library, const Gains& gains,
                             double desired_speed, const EpisodeParams& params,
                             const EpisodeHooks& hooks) {
  return RunSimEpisode(sim, library.ForSpeed(desired_speed), &library, gains, desired_speed, params,
                       Disturbance{}, hooks);
}

pb::EpisodeResult RunEpisode(sim::Simulation* sim, const GaitLibrary& library, const Gains& gains,
                             double desired_speed, const EpisodeParams& params,
                             const Disturbance& disturbance, const EpisodeHooks& hooks) {
  return RunSimEpisode(sim, library.ForSpeed(desired_speed), &library, gains, desired_speed, params,
                       disturbance, hooks);
}

}  // namespace ramone::control

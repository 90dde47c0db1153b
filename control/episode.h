#pragma once

#include "control/disturbance.h"
#include "control/episode_params.h"
#include "control/gait_library.h"
#include "control/hzd_controller.h"
#include "control/robot_interface.h"
#include "proto/episode.pb.h"
#include "sim/simulation.h"
#include "sim/trace_writer.h"

namespace ramone::control {

// Optional per-step hooks of an episode, for tests and tracing.
struct EpisodeHooks {
  // The simulation overload only: one row every trace_every steps and at the end.
  sim::TraceWriter* trace = nullptr;
  int trace_every = 10;
  // Replaces the controller's commands after it ran (tests: hold a pose, force a fall).
  // Called with the sensors, the controller's stance leg and the commands to edit.
  void (*override_commands)(void* user, const Sensors&, int stance_leg,
                            sim::ActuatorArray* u) = nullptr;
  // Called after the controller detected a touchdown, before the commands are written, with
  // the sensors, the number of touchdowns so far and the new stance leg.
  void (*on_touchdown)(void* user, const Sensors&, int steps, int stance_leg) = nullptr;
  // Called after every control step's Read with the new sensors, the step's index and
  // whether it is the episode's last planned step.
  void (*after_step)(void* user, const Sensors&, long step, bool last) = nullptr;
  void* user = nullptr;
};

// Runs one episode on `robot`, which its owner has placed (and Init-ed): Enable, then per
// control period Read, HzdController, Write, for params.duration_s, then Disable; and scores
// it (control/score.h) with the model's mass and gravity. Episode time is the number of
// control periods times robot->period().
// The episode ends early on a fall: hip axis below min_hip_height_m, |pitch| above
// max_pitch_rad, an illegal ground contact, a non-finite state, or no touchdown for
// stall_time_s. A fall is a result, never an exception. The energy is the sum over periods
// of max(0, electrical_power) * period. On a free-running robot (RobotInterface::free_running)
// episode times are the readings' (time since the first reading) and the loop runs until the
// robot's time reaches duration_s; on the model they are exact period multiples.
// With params.start = START_STANDING the episode begins with the standing start's start-up phase
// (control/standing_start.h: its plan from the model and the gait), then the walking
// controller takes over with leg 0 in stance; the owner has placed the robot in the plan's
// pose.
// A failed interface call (Status not ok) aborts the episode: motors are disabled and the
// result has aborted = true, abort_reason naming the call and the status, cost +infinity.
// hooks.trace must be null here (it is the simulation overload's).
//
// Swing-foot scuffs (EpisodeResult.scuffs), counted on the contacts read, at most one per step:
// a step scuffs when its swing foot, after lift-off (10 ms off the ground without a break),
// touches the ground at a phase below the controller's touchdown phase, or touches and leaves
// again without the controller taking the contact as the touchdown; and when the swing foot
// never lifts off before the touchdown that ends the step (it was dragged). The contact that
// ends the step is not a scuff; a scuff in the unfinished last step counts.
pb::EpisodeResult RunEpisode(RobotInterface* robot, const sim::ModelParams& model, const Gait& gait,
                             const Gains& gains, double desired_speed, const EpisodeParams& params,
                             const EpisodeHooks& hooks = {});

// The same with the gait library.ForSpeed(desired_speed); a standing start above the standing
// start's max_direct_speed then begins on a slower gait of the library and ramps up to the
// desired speed (control/standing_start.h: StandingStartGait, the speed ramp), so the owner
// places the robot in the pose of StandingStartGait's plan. What the backends run (the
// simulation's and the robot's), so that the sim-gate screens exactly the robot's episode.
pb::EpisodeResult RunEpisode(RobotInterface* robot, const sim::ModelParams& model,
                             const GaitLibrary& library, const Gains& gains, double desired_speed,
                             const EpisodeParams& params, const EpisodeHooks& hooks = {});

// The same episode on the ODE model: places the robot at the start of a step of `gait`
// (leg 0 in stance), or in the standing start's pose (params.start), and runs it on a SimRobot
// with params.control_period_s / time_step physics steps per control period (one by
// default). Throws std::invalid_argument when the period is not a whole multiple of the step
// or the gait gives no standing pose.
//
// Pure function of (model, gait, gains, speed, params): `sim` is reset at the start, so one
// Simulation serves any number of episodes with the same result for the same inputs. The
// step loop allocates nothing (tracing aside). wall_time is the result's only clock value.
pb::EpisodeResult RunEpisode(sim::Simulation* sim, const Gait& gait, const Gains& gains,
                             double desired_speed, const EpisodeParams& params,
                             const EpisodeHooks& hooks = {});

// The same under a Disturbance (robust evaluation; the sim built from ModelForScenario): the
// initial state perturbed (PerturbInitialState) and the SimRobot wrapped in a DisturbedRobot
// (the push on the main body for t in [push_time, push_time + push_duration), the readings
// through a SensorLayer: noise, delay), so the episode, like one on the robot, sees only what
// the sensors report. With Disturbance{} it equals the overload above bit for bit.
pb::EpisodeResult RunEpisode(sim::Simulation* sim, const Gait& gait, const Gains& gains,
                             double desired_speed, const EpisodeParams& params,
                             const Disturbance& disturbance, const EpisodeHooks& hooks = {});

// The two above with the gait library (the speed ramp of a fast standing start, as the
// RobotInterface overload with the library).
pb::EpisodeResult RunEpisode(sim::Simulation* sim, const GaitLibrary& library, const Gains& gains,
                             double desired_speed, const EpisodeParams& params,
                             const EpisodeHooks& hooks = {});
pb::EpisodeResult RunEpisode(sim::Simulation* sim, const GaitLibrary& library, const Gains& gains,
                             double desired_speed, const EpisodeParams& params,
                             const Disturbance& disturbance, const EpisodeHooks& hooks = {});

}  // namespace ramone::control

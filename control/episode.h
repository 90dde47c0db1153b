#pragma once

#include "control/cost.h"
#include "control/disturbance.h"
#include "control/gait_library.h"
#include "control/hzd_controller.h"
#include "proto/ramone.pb.h"
#include "sim/simulation.h"
#include "sim/trace_writer.h"

namespace ramone::control {

// Optional per-step hooks of an episode, for tests and tracing.
struct EpisodeHooks {
  sim::TraceWriter* trace = nullptr;  // one row every trace_every steps and at the end
  int trace_every = 10;
  // Replaces the controller's commands after it ran (tests: hold a pose, force a fall).
  // Called with the sensors, the controller's stance leg and the commands to edit.
  void (*override_commands)(void* user, const sim::Sensors&, int stance_leg,
                            sim::ActuatorArray* u) = nullptr;
  // Called after the controller detected a touchdown, before the step is simulated, with the
  // simulation, the number of touchdowns so far and the new stance leg.
  void (*on_touchdown)(void* user, const sim::Simulation&, int steps, int stance_leg) = nullptr;
  void* user = nullptr;
};

// Runs one episode: places the robot at the start of a step of `gait` (leg 0 in stance),
// walks it with HzdController for params.duration_s and scores it (control/cost.h).
// The episode ends early on a fall: hip axis below min_hip_height_m, |pitch| above
// max_pitch_rad, an illegal ground contact, a non-finite state, or no touchdown for
// stall_time_s. A fall is a result, never an exception.
//
// Pure function of (model, gait, gains, speed, params): `sim` is reset at the start, so one
// Simulation serves any number of episodes with the same result for the same inputs. The
// step loop allocates nothing (tracing aside). wall_time is the result's only clock value.
//
// Swing-foot scuffs (EpisodeResult.scuffs), counted on the true contacts, at most one per step:
// a step scuffs when its swing foot, after lift-off (10 ms off the ground without a break),
// touches the ground at a phase below the controller's touchdown phase, or touches and leaves
// again without the controller taking the contact as the touchdown; and when the swing foot
// never lifts off before the touchdown that ends the step (it was dragged). The contact that
// ends the step is not a scuff; a scuff in the unfinished last step counts.
pb::EpisodeResult RunEpisode(sim::Simulation* sim, const Gait& gait, const Gains& gains,
                             double desired_speed, const EpisodeParams& params,
                             const EpisodeHooks& hooks = {});

// The same under a Disturbance (robust evaluation; the sim built from ModelForScenario): the
// initial state perturbed (PerturbInitialState), the push applied as an external force on the
// main body for t in [push_time, push_time + push_duration), and the controller reading its
// sensors through a SensorLayer (noise, delay). Fall detection, scoring and the scuff count
// use the true state. With Disturbance{} it equals the overload above bit for bit.
pb::EpisodeResult RunEpisode(sim::Simulation* sim, const Gait& gait, const Gains& gains,
                             double desired_speed, const EpisodeParams& params,
                             const Disturbance& disturbance, const EpisodeHooks& hooks = {});

}  // namespace ramone::control

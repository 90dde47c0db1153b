#pragma once

namespace ramone::control {

// The start push of the walking controller (HzdController, control/hzd_controller.h): an
// episode that starts slower than the gait's orbit gets help in its first step, in proportion
// to the start's relative speed deficit
//   d = clamp(1 - x_dot(0) / v_x,orbit(0), 0, 0.5),
// at desired speeds up to max_speed, fading linearly to nothing by phase `phase`, first step
// only, in two parts (each off at 0):
//   knee  the trailing (swing) knee extends early:  swing knee r += gain d (1 - s / phase)
//   lean  the main body leans further forward:      pitch target -= lean d (1 - s / phase)
//         only when the first step starts at its touchdown (an orbit start), not at a standing
//         start's hand-over mid-step, where d compares the hand-over's speed with the orbit's
//         at touchdown and the vault is already under way.
// The lean moves the main body's centre of mass (0.14 m above the hip) ahead over the stance
// foot, where the vault over it is decided: at 0.1 m/s the orbit's hip slows from 0.2 m/s at
// touchdown to 0.05 m/s over the foot, and a start at 0.91 of its speed rolls back
// (docs/codesign.md).
// An episode's (EpisodeParams, control/episode_params.h, from pb::EpisodeConfig's start_push,
// start_push_phase, start_push_max_speed and start_lean).
struct StartPush {
  double gain = 0.0;       // rad of knee extension per unit of relative speed deficit
  double phase = 0.5;      // phase at which the push has faded out
  double max_speed = 0.0;  // m/s; above this desired speed no push
  double lean = 0.0;       // rad of forward lean per unit of relative speed deficit

  // The relative speed deficit d of a start at hip speed `start_speed` (m/s) on a gait whose
  // orbit starts at `orbit_speed`, walking at `desired_speed`; 0 above max_speed or for
  // orbit_speed <= 0.
  double Deficit(double desired_speed, double start_speed, double orbit_speed) const;
  // The knee push's amplitude gain d (rad); 0 when it is off.
  double Amplitude(double desired_speed, double start_speed, double orbit_speed) const;
  // The lean's amplitude lean d (rad); 0 when it is off.
  double LeanAmplitude(double desired_speed, double start_speed, double orbit_speed) const;
};

// The push of an episode that starts on a gait with a start push of its own (pb.Gait.start_push,
// start_push_phase and start_lean, each 0 for the episode's): the gait's gain and lean replace
// the episode's, and a gait that names either pushes at any desired speed (a gait's push is for
// its own speed); the gait's phase replaces the episode's.
StartPush WithGaitStartPush(const StartPush& episode, double gait_gain, double gait_phase,
                            double gait_lean);

}  // namespace ramone::control

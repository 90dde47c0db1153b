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
// The step recovery: at every touchdown after the first, both parts act again for the step it
// begins, scaled by `recovery`, on that touchdown's relative speed error
//   e = clamp(1 - x_dot(t_td) / v_x,orbit(0), -kMaxRecoverySurplus, 0.5):
// a step that begins slower than the orbit is pushed and leaned forward, one that begins faster
// gets the opposite (the trailing knee flexed early, the main body leaned back), which brakes
// it. The surplus side is clamped tighter: clamped at -0.5 instead, the fast steps after a
// standing start's hand-over leaned co-designed 0.1 m/s gaits back until they fell; at -0.2
// they walk (docs/robustness.md, "The step recovery"). It acts on the push of a gait whose own
// push is set, and in the standing start's speed ramp as on any step; in the first step there
// is only the start push. The reference is the gait's initial state: a co-designed gait's is
// its orbit's touchdown (control/codesign.h), the built-in library's is constructed and far from
// it at 0.8-0.9 m/s, where the recovery then brakes every step.
// An episode's (EpisodeParams, control/episode_params.h, from pb::EpisodeConfig's start_push,
// start_push_phase, start_push_max_speed, start_lean and step_recovery).
struct StartPush {
  static constexpr double kMaxRecoverySurplus = 0.2;

  double gain = 0.0;       // rad of knee extension per unit of relative speed deficit
  double phase = 0.5;      // phase at which the push has faded out
  double max_speed = 0.0;  // m/s; above this desired speed no push
  double lean = 0.0;       // rad of forward lean per unit of relative speed deficit
  double recovery = 0.0;   // the step recovery's share of gain and lean; 0: off

  // The knee push's and the lean's amplitudes (rad) for one step.
  struct Amplitudes {
    double knee = 0.0, lean = 0.0;
  };

  // The relative speed deficit d of a start at hip speed `start_speed` (m/s) on a gait whose
  // orbit starts at `orbit_speed`, walking at `desired_speed`; 0 above max_speed or for
  // orbit_speed <= 0.
  double Deficit(double desired_speed, double start_speed, double orbit_speed) const;
  // The knee push's amplitude gain d (rad); 0 when it is off.
  double Amplitude(double desired_speed, double start_speed, double orbit_speed) const;
  // The lean's amplitude lean d (rad); 0 when it is off.
  double LeanAmplitude(double desired_speed, double start_speed, double orbit_speed) const;
  // The step recovery's amplitudes for a step that begins at hip speed `touchdown_speed`:
  // recovery e (gain, lean), negative for a fast step; zero when it is off, above max_speed or
  // for orbit_speed <= 0.
  Amplitudes Recovery(double desired_speed, double touchdown_speed, double orbit_speed) const;
};

// A gait's own start push (pb.Gait.start_push, start_push_phase, start_lean, step_recovery;
// each 0 for the episode's).
struct GaitPush {
  double gain = 0.0, phase = 0.0, lean = 0.0, recovery = 0.0;
};

// The push of an episode that starts on a gait with a start push of its own: the gait's gain,
// lean and recovery replace the episode's, and a gait that names any of them pushes at any
// desired speed (a gait's push is for its own speed); the gait's phase replaces the episode's.
StartPush WithGaitStartPush(const StartPush& episode, const GaitPush& gait);

}  // namespace ramone::control

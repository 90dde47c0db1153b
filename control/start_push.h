#pragma once

namespace ramone::control {

// The start push of the walking controller (HzdController, control/hzd_controller.h), off when
// gain = 0: an episode that starts slower than the gait's orbit extends the trailing (swing)
// knee early in the first step, in proportion to the start's relative speed deficit
//   d = clamp(1 - x_dot(0) / v_x,orbit(0), 0, 0.5):
//   swing knee r += gain d (1 - s / phase) for s < phase, first step only,
// at desired speeds up to max_speed. An episode's (EpisodeParams, control/episode_params.h,
// from pb::EpisodeConfig's start_push, start_push_phase and start_push_max_speed).
struct StartPush {
  double gain = 0.0;       // rad per unit of relative speed deficit
  double phase = 0.5;      // phase at which the push has faded out
  double max_speed = 0.0;  // m/s; above this desired speed no push

  // The push's amplitude gain d (rad) for a start at hip speed `start_speed` (m/s) on a gait
  // whose orbit starts at `orbit_speed`, walking at `desired_speed`; 0 when the push is off,
  // above max_speed or for orbit_speed <= 0.
  double Amplitude(double desired_speed, double start_speed, double orbit_speed) const;
};

// The push of an episode that starts on a gait with a start push of its own (pb.Gait.start_push
// and start_push_phase, each 0 for the episode's): the gait's gain replaces the episode's and
// applies at any desired speed (a gait's push is for its own speed); the gait's phase replaces
// the episode's.
StartPush WithGaitStartPush(const StartPush& episode, double gait_gain, double gait_phase);

}  // namespace ramone::control

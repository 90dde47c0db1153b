#pragma once

#include <array>
#include <cstdint>
#include <string_view>

#include "proto/ramone.pb.h"

namespace ramone::control {

// How an episode begins: on the gait's orbit (simulation only) or standing still
// (control/standing_start.h).
enum class EpisodeStart : std::uint8_t { kOrbit, kStanding };

// What an episode is, resolved from pb::EpisodeConfig with these defaults.
struct EpisodeParams {
  double duration_s = 7.0;         // t_sim of the paper
  double stall_time_s = 3.0;       // no touchdown for this long ends the episode as a fall
  double min_distance_m = 0.05;    // CoT's distance is clamped below at this (m)
  double speed_tolerance = 0.25;   // walking: |mean speed - desired| <= this * desired
  int min_steps = 6;               // walking: at least this many alternating steps
  double min_hip_height_m = 0.25;  // fall: hip axis below this height (m)
  double max_pitch_rad = 0.9;      // fall: |main body pitch| above this (rad)
  EpisodeStart start = EpisodeStart::kOrbit;
  double control_period_s = 0.0;  // controller period (s); 0: one model time step
  // The controller's start push (ControllerParams, control/hzd_controller.h); 0: off.
  double start_push = 0.0;
  double start_push_phase = 0.5;
  double start_push_max_speed = 0.0;
};

// Fills the defaults of unset fields. Throws std::invalid_argument naming the field when a set
// value is out of range (non-finite, duration <= 0, stall <= 0, distance <= 0, tolerance <= 0,
// min_steps < 1, height <= 0, pitch <= 0, control period <= 0, start push outside [0, 5] rad,
// its phase outside (0, 1], its maximum speed outside [0, 2] m/s).
EpisodeParams ResolveEpisodeParams(const pb::EpisodeConfig& config);

// The paper's cost constants ("Evaluating Performance").
inline constexpr double kFallBase = 100.0;      // cost of any fall
inline constexpr double kFallPerSecond = 20.0;  // per second of t_sim left after the fall
inline constexpr double kCotWeight = 30.0;
inline constexpr double kSpeedWeight = 1000.0;  // per (m/s)^2 of speed error
inline constexpr int kSpeedWindowSteps = 6;     // mean speed over the last six steps

enum class FallReason : std::uint8_t {
  kNone,
  kLowBody,
  kPitch,
  kIllegalContact,
  kNonFinite,
  kStall
};
std::string_view FallReasonName(FallReason reason);

// The bookkeeping of one episode: the touchdowns, the main body's travel, the energy and how
// it ended. Fixed storage (a ring of the last kSpeedWindowSteps + 1 touchdowns), so recording never
// allocates. Times in s, positions in m (the main body's hip axis), energy in J.
class EpisodeLog {
 public:
  void Start(double time, double body_x, int stance_leg);
  // A touchdown of `leg` at `time` with the main body at `body_x`. A touchdown by the leg that
  // was already in stance breaks the alternation.
  void Touchdown(double time, double body_x, int leg);
  void Fall(double time, FallReason reason);
  // The episode's end (the fall time after a fall) with the positive electrical energy spent.
  void End(double time, double body_x, double energy_j);

  int steps() const { return steps_; }
  bool alternating() const { return alternating_; }
  bool fell() const { return reason_ != FallReason::kNone; }
  FallReason reason() const { return reason_; }
  double fall_time() const { return fall_time_; }
  double last_touchdown_time() const { return last_touchdown_time_; }
  double start_time() const { return start_time_; }
  double start_x() const { return start_x_; }
  double end_time() const { return end_time_; }
  double end_x() const { return end_x_; }
  double energy_j() const { return energy_j_; }
  // Time and body position where the mean-speed window begins: the touchdown that began the
  // sixth-last completed step (touchdown N-6 of N; touchdown 0 is the start).
  double window_start_time() const;
  double window_start_x() const;

 private:
  struct Mark {
    double time = 0.0;
    double x = 0.0;
  };
  std::array<Mark, kSpeedWindowSteps + 1> ring_{};  // touchdowns N-6 .. N
  int steps_ = 0;
  int stance_leg_ = 0;
  bool alternating_ = true;
  FallReason reason_ = FallReason::kNone;
  double fall_time_ = 0.0;
  double start_time_ = 0.0, start_x_ = 0.0;
  double end_time_ = 0.0, end_x_ = 0.0;
  double last_touchdown_time_ = 0.0;
  double energy_j_ = 0.0;
};

// Scores a finished log (wall_time left 0, the caller fills it):
//   distance  d = x_end - x_start;  CoT = E / (m g max(d, min_distance))
//   mean speed = (x_end - x_w) / (t_end - t_w) over the window above (0 for an empty window)
//   cost = 100 + 20 (t_sim - t_fall)               on a fall (a stall included)
//   cost = 30 CoT + 1000 (desired - mean speed)^2  otherwise
//   walking = no fall, steps >= min_steps, alternating, |mean - desired| <= tolerance * desired
// mass_kg is the robot's total mass, gravity in m/s^2.
pb::EpisodeResult Score(const EpisodeLog& log, const EpisodeParams& params, double desired_speed,
                        double mass_kg, double gravity);

}  // namespace ramone::control

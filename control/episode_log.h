#pragma once

#include <array>

#include "control/fall_reason.h"

namespace ramone::control {

// The mean speed is taken over the last six steps (the paper's "Evaluating Performance").
inline constexpr int kSpeedWindowSteps = 6;

// The bookkeeping of one episode: the touchdowns, the main body's travel, the energy and how
// it ended. Fixed storage (a ring of the last kSpeedWindowSteps + 1 touchdowns), so recording never
// allocates. Times in s, positions in m (the main body's hip axis), energy in J.
class EpisodeLog {
 public:
  void Start(double time, double body_x, int stance_leg);
  // A touchdown of `leg` at `time` with the main body at `body_x`. A touchdown by the leg that
  // was already in stance breaks the alternation.
  void Touchdown(double time, double body_x, int leg);
  // The first fall wins; later calls are ignored.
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

}  // namespace ramone::control

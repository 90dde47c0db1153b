#pragma once

#include <cstdio>
#include <string>

#include "sim/simulation.h"

namespace ramone::sim {

// Writes a simulation trace as CSV, one row per call to Write. Columns (SI units, angles
// rad, conventions of sim/state.h; bodies: main, thigh0, shank0, thigh1, shank1):
//   t,
//   <body>_x, <body>_y, <body>_angle, <body>_vx, <body>_vy, <body>_w   (COM, per body)
//   hip_x, hip_y, pitch,
//   alpha_<i>, phi_<i>, tau_s_<i>, u_<i>        (i = l0_hip, l0_knee, l1_hip, l1_knee)
//   knee<l>_x, knee<l>_y, foot<l>_x, foot<l>_y, contact<l>, contact<l>_x,
//   fx<l>, fy<l>   (l = 0, 1; the ground's force on the foot during the last step, N:
//                   tangential fx along x and normal fy)
//   p_el, energy, illegal
// Throws std::runtime_error when the file cannot be opened or written.
class TraceWriter {
 public:
  explicit TraceWriter(const std::string& path);
  ~TraceWriter();
  TraceWriter(const TraceWriter&) = delete;
  TraceWriter& operator=(const TraceWriter&) = delete;

  // Appends one row for the simulation's current state; `report` is the last step's.
  void Write(const Simulation& sim, const StepReport& report);
  // Flushes and closes; throws std::runtime_error on a write error.
  void Close();

 private:
  std::string path_;
  std::FILE* file_ = nullptr;
};

}  // namespace ramone::sim

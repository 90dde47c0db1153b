#pragma once

#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include "control/robot_interface.h"
#include "proto/task.pb.h"
#include "sim/model_params.h"
#include "worker/robot/supervisor.h"

namespace ramone::robot {

// The record of one robot trial: per control period the readings and the commands sent,
// kept in memory during the trial (storage reserved up front: no allocation or file I/O in
// the control loop) and written or packed afterwards.
//
// The samples file <stem>.csv, one row per period, columns (SI, sim/state.h signs):
//   t, hip_x, hip_y, pitch, hip_vx, pitch_rate,
//   alpha_<i>, phi_<i>, u_<i>, current_<i>      (i = l0_hip, l0_knee, l1_hip, l1_knee)
//   knee<l>_x, knee<l>_y, foot<l>_x, foot<l>_y, contact<l>   (l = 0, 1; forward kinematics)
//   bus_voltage, bus_current, p_el
//   cycle_late_s   how late the control cycle of this row started against its deadline (wall
//                  clock, s; nan when not measured: the first cycle, an unpaced robot)
// (the columns scripts/plot_trace draws, and the control loop's timing: scripts/robot-timing), and
// the events file <stem>_events.csv: time_s, wall_s, event, actuator, value, detail, one row per
// supervisor event, then a last row "end" with the reason the trial ended as its detail.
class TrialTrace {
 public:
  TrialTrace(const sim::ModelParams& model, std::size_t max_rows);
  void Clear();
  void Add(const control::Sensors& sensors, const control::Commands& sent,
           double cycle_late_s = std::numeric_limits<double>::quiet_NaN());
  std::size_t rows() const { return rows_.size(); }

  // The samples file's text with every stride-th row (rows 0, stride, 2 stride, ...; stride >= 1).
  std::string SamplesCsv(std::size_t stride = 1) const;
  // The events file's text; the "end" row at the last sample's time.
  std::string EventsCsv(const std::vector<SafetyEvent>& events,
                        const std::string& end_reason) const;

  // Writes both files into dir (created when missing) as <stem>.csv and <stem>_events.csv.
  // Throws std::runtime_error when a file cannot be written.
  void Write(const std::string& dir, const std::string& stem,
             const std::vector<SafetyEvent>& events, const std::string& end_reason) const;

  // Both files compressed for the result (pb::RobotTrace), their compressed sizes together at
  // most max_bytes: all rows when they fit, else every row_stride-th row with the smallest
  // stride that fits (the events are always whole; when even they exceed max_bytes, no sample
  // row is sent and row_stride = rows). max_bytes > 0.
  pb::RobotTrace Pack(const std::vector<SafetyEvent>& events, const std::string& end_reason,
                      std::size_t max_bytes) const;

 private:
  struct Row {
    control::Sensors s;
    control::Commands u;
    double cycle_late_s;
  };
  sim::ModelParams model_;
  std::size_t max_rows_;
  std::vector<Row> rows_;
};

}  // namespace ramone::robot

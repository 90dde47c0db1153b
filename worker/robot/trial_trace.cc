#include "worker/robot/trial_trace.h"

#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "sim/kinematics.h"

namespace ramone::robot {

TrialTrace::TrialTrace(const sim::ModelParams& model, std::size_t max_rows)
    : model_(model), max_rows_(max_rows) {
  rows_.reserve(max_rows);
}

void TrialTrace::Clear() { rows_.clear(); }

void TrialTrace::Add(const control::Sensors& s, const control::Commands& u) {
  if (rows_.size() < max_rows_) rows_.push_back({s, u});
}

void TrialTrace::Write(const std::string& dir, const std::string& stem,
                       const std::vector<SafetyEvent>& events,
                       const std::string& end_reason) const {
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/" + stem + ".csv";
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) throw std::runtime_error("cannot write " + path);
  static const char* kNames[4] = {"l0_hip", "l0_knee", "l1_hip", "l1_knee"};
  std::fprintf(f, "t,hip_x,hip_y,pitch,hip_vx,pitch_rate");
  for (const char* q : {"alpha", "phi", "u", "current"}) {
    for (const char* n : kNames) std::fprintf(f, ",%s_%s", q, n);
  }
  for (int l = 0; l < 2; ++l) {
    std::fprintf(f, ",knee%d_x,knee%d_y,foot%d_x,foot%d_y,contact%d", l, l, l, l, l);
  }
  std::fprintf(f, ",bus_voltage,bus_current,p_el\n");
  for (const Row& r : rows_) {
    const control::Sensors& s = r.s;
    std::fprintf(f, "%.6f,%.6g,%.6g,%.6g,%.6g,%.6g", s.time, s.q.x, s.q.y, s.q.pitch, s.q_dot.x,
                 s.q_dot.pitch);
    for (int i = 0; i < 4; ++i) std::fprintf(f, ",%.6g", s.q.joint[i]);
    for (int i = 0; i < 4; ++i) std::fprintf(f, ",%.6g", s.motor[i]);
    for (int i = 0; i < 4; ++i) std::fprintf(f, ",%.6g", r.u.torque[i]);
    for (int i = 0; i < 4; ++i) std::fprintf(f, ",%.6g", s.current[i]);
    for (int l = 0; l < 2; ++l) {
      const sim::LegPoints p = sim::LegGeometry(model_, s.q, l);
      std::fprintf(f, ",%.6g,%.6g,%.6g,%.6g,%d", p.knee.x, p.knee.y, p.foot.x, p.foot.y,
                   s.contact[l] ? 1 : 0);
    }
    std::fprintf(f, ",%.6g,%.6g,%.6g\n", s.bus_voltage, s.bus_current, s.electrical_power);
  }
  const bool ok = std::fclose(f) == 0;
  if (!ok) throw std::runtime_error("cannot write " + path);

  const std::string epath = dir + "/" + stem + "_events.csv";
  f = std::fopen(epath.c_str(), "w");
  if (f == nullptr) throw std::runtime_error("cannot write " + epath);
  std::fprintf(f, "time_s,wall_s,event,actuator,value,detail\n");
  for (const SafetyEvent& e : events) {
    std::fprintf(f, "%.6f,%.6f,%s,%d,%.6g,\n", e.time_s, e.wall_s, SafetyEventName(e.kind),
                 e.actuator, e.value);
  }
  const double t_end = rows_.empty() ? 0.0 : rows_.back().s.time;
  std::string reason = end_reason;
  for (char& c : reason) {
    if (c == ',' || c == '\n') c = ';';
  }
  std::fprintf(f, "%.6f,,end,-1,0,%s\n", t_end, reason.c_str());
  if (std::fclose(f) != 0) throw std::runtime_error("cannot write " + epath);
}

}  // namespace ramone::robot

#include "worker/robot/trial_trace.h"

#include <spdlog/fmt/fmt.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iterator>
#include <stdexcept>

#include "proto/zlib_codec.h"
#include "sim/kinematics.h"

namespace ramone::robot {
namespace {

void WriteFile(const std::string& path, const std::string& text) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) throw std::runtime_error("cannot write " + path);
  const bool wrote = std::fwrite(text.data(), 1, text.size(), f) == text.size();
  if (std::fclose(f) != 0 || !wrote) throw std::runtime_error("cannot write " + path);
}

}  // namespace

TrialTrace::TrialTrace(const sim::ModelParams& model, std::size_t max_rows)
    : model_(model), max_rows_(max_rows) {
  rows_.reserve(max_rows);
}

void TrialTrace::Clear() { rows_.clear(); }

void TrialTrace::Add(const control::Sensors& s, const control::Commands& u, double cycle_late_s) {
  if (rows_.size() < max_rows_) rows_.push_back({s, u, cycle_late_s});
}

std::string TrialTrace::SamplesCsv(std::size_t stride) const {
  if (stride < 1) throw std::invalid_argument("TrialTrace::SamplesCsv: stride must be >= 1");
  static const char* kNames[4] = {"l0_hip", "l0_knee", "l1_hip", "l1_knee"};
  std::string out = "t,hip_x,hip_y,pitch,hip_vx,pitch_rate";
  auto it = std::back_inserter(out);
  for (const char* q : {"alpha", "phi", "u", "current"}) {
    for (const char* n : kNames) fmt::format_to(it, ",{}_{}", q, n);
  }
  for (int l = 0; l < 2; ++l) {
    fmt::format_to(it, ",knee{0}_x,knee{0}_y,foot{0}_x,foot{0}_y,contact{0}", l);
  }
  out += ",bus_voltage,bus_current,p_el,cycle_late_s\n";
  out.reserve(out.size() + (rows_.size() / stride + 1) * 400);
  for (std::size_t k = 0; k < rows_.size(); k += stride) {
    const Row& r = rows_[k];
    const control::Sensors& s = r.s;
    fmt::format_to(it, "{:.6f},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g}", s.time, s.q.x, s.q.y, s.q.pitch,
                   s.q_dot.x, s.q_dot.pitch);
    for (int i = 0; i < 4; ++i) fmt::format_to(it, ",{:.6g}", s.q.joint[i]);
    for (int i = 0; i < 4; ++i) fmt::format_to(it, ",{:.6g}", s.motor[i]);
    for (int i = 0; i < 4; ++i) fmt::format_to(it, ",{:.6g}", r.u.torque[i]);
    for (int i = 0; i < 4; ++i) fmt::format_to(it, ",{:.6g}", s.current[i]);
    for (int l = 0; l < 2; ++l) {
      const sim::LegPoints p = sim::LegGeometry(model_, s.q, l);
      fmt::format_to(it, ",{:.6g},{:.6g},{:.6g},{:.6g},{}", p.knee.x, p.knee.y, p.foot.x, p.foot.y,
                     s.contact[l] ? 1 : 0);
    }
    fmt::format_to(it, ",{:.6g},{:.6g},{:.6g},{:.6g}\n", s.bus_voltage, s.bus_current,
                   s.electrical_power, r.cycle_late_s);
  }
  return out;
}

std::string TrialTrace::EventsCsv(const std::vector<SafetyEvent>& events,
                                  const std::string& end_reason) const {
  std::string out = "time_s,wall_s,event,actuator,value,detail\n";
  auto it = std::back_inserter(out);
  for (const SafetyEvent& e : events) {
    fmt::format_to(it, "{:.6f},{:.6f},{},{},{:.6g},\n", e.time_s, e.wall_s, SafetyEventName(e.kind),
                   e.actuator, e.value);
  }
  const double t_end = rows_.empty() ? 0.0 : rows_.back().s.time;
  std::string reason = end_reason;
  for (char& c : reason) {
    if (c == ',' || c == '\n') c = ';';
  }
  fmt::format_to(it, "{:.6f},,end,-1,0,{}\n", t_end, reason);
  return out;
}

void TrialTrace::Write(const std::string& dir, const std::string& stem,
                       const std::vector<SafetyEvent>& events,
                       const std::string& end_reason) const {
  std::filesystem::create_directories(dir);
  WriteFile(dir + "/" + stem + ".csv", SamplesCsv());
  WriteFile(dir + "/" + stem + "_events.csv", EventsCsv(events, end_reason));
}

pb::RobotTrace TrialTrace::Pack(const std::vector<SafetyEvent>& events,
                                const std::string& end_reason, std::size_t max_bytes) const {
  if (max_bytes < 1) throw std::invalid_argument("TrialTrace::Pack: max_bytes must be > 0");
  pb::RobotTrace t;
  const std::string ev = EventsCsv(events, end_reason);
  t.set_events(wire::ZlibCompress(ev));
  t.set_events_size(ev.size());
  t.set_rows(static_cast<uint32_t>(rows_.size()));
  const std::size_t n = std::max<std::size_t>(rows_.size(), 1);
  std::size_t stride = 1;
  while (true) {
    const std::string csv = SamplesCsv(stride);
    std::string z = wire::ZlibCompress(csv);
    if (z.size() + t.events().size() <= max_bytes || stride >= n) {
      if (z.size() + t.events().size() > max_bytes) {
        // Not even one row fits beside the events: the header only.
        const std::string header = csv.substr(0, csv.find('\n') + 1);
        z = wire::ZlibCompress(header);
        t.set_samples_size(header.size());
      } else {
        t.set_samples_size(csv.size());
      }
      t.set_samples(std::move(z));
      t.set_row_stride(static_cast<uint32_t>(stride));
      return t;
    }
    // Scale the stride by the excess (the compressed size is about proportional to the rows),
    // at least one more each round.
    const double room = static_cast<double>(max_bytes) - static_cast<double>(t.events().size());
    const double scale = room > 0 ? static_cast<double>(z.size()) / room : static_cast<double>(n);
    stride = std::min(n, std::max(stride + 1, static_cast<std::size_t>(std::ceil(
                                                  static_cast<double>(stride) * scale * 1.02))));
  }
}

}  // namespace ramone::robot

#include "worker/robot/trial_trace.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "proto/zlib_codec.h"
#include "sim/standing.h"

namespace ramone::robot {
namespace {

std::string Read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(TrialTraceTest, WritesRowsWithTheStickFigureColumnsAndTheEvents) {
  const sim::ModelParams model;
  TrialTrace trace(model, 2);
  control::Sensors s;
  s.q = sim::StandingPose(model, 0.2, -0.4);
  s.contact = {true, false};
  control::Commands u;
  u.torque = {1.5, 0, 0, 0};
  trace.Add(s, u);  // the first cycle: no start error measured
  s.time = 0.001;
  trace.Add(s, u, 37.5e-6);
  trace.Add(s, u);  // beyond the reserved rows: dropped
  EXPECT_EQ(trace.rows(), 2u);
  const std::string dir = ::testing::TempDir() + "/trial_trace_test";
  std::vector<SafetyEvent> events = {{0.001, 0.002, SafetyEventKind::kJointLimit, 1, -2.5}};
  trace.Write(dir, "trial_1", events, "Read: fault: joint limit, motors off");
  const std::string csv = Read(dir + "/trial_1.csv");
  const std::string header = csv.substr(0, csv.find('\n'));
  for (const char* col : {"t,", "hip_x", "hip_y", "pitch", "knee0_x", "foot1_y", "contact0",
                          "u_l0_hip", "current_l1_knee", "p_el"}) {
    EXPECT_NE(header.find(col), std::string::npos) << col;
  }
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 3);
  // The last column: each row's cycle start error, nan where none was measured.
  std::istringstream lines(csv);
  std::vector<std::string> last;
  for (std::string line; std::getline(lines, line);)
    last.push_back(line.substr(line.rfind(',') + 1));
  EXPECT_EQ(last, (std::vector<std::string>{"cycle_late_s", "nan", "3.75e-05"}));
  const std::string ev = Read(dir + "/trial_1_events.csv");
  EXPECT_NE(ev.find("joint limit,1,-2.5"), std::string::npos);
  EXPECT_NE(ev.find("end,-1,0,Read: fault: joint limit; motors off"), std::string::npos);
  std::filesystem::remove_all(dir);
}

// A trace of n periods of a standing robot with a little motion, so rows differ.
TrialTrace Trace(const sim::ModelParams& model, int n) {
  TrialTrace trace(model, static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    control::Sensors s;
    s.q = sim::StandingPose(model, 0.2 + 0.01 * std::sin(0.01 * k), -0.4);
    s.time = 0.001 * k;
    s.q.x = 0.0004 * k;
    s.bus_voltage = 48.0 + 0.1 * std::sin(0.3 * k);
    s.bus_current = 1.0 + 0.5 * std::cos(0.07 * k);
    s.contact = {true, k % 300 < 150};
    control::Commands u;
    u.torque = {std::sin(0.02 * k), std::cos(0.02 * k), 0.5, -0.5};
    trace.Add(s, u);
  }
  return trace;
}

TEST(TrialTraceTest, PackCarriesExactlyTheFilesWriteWrites) {
  const sim::ModelParams model;
  const TrialTrace trace = Trace(model, 3000);
  const std::vector<SafetyEvent> events = {{1.2, 1.3, SafetyEventKind::kWatchdog, -1, 0.011}};
  const pb::RobotTrace packed = trace.Pack(events, "aborted: Read: timeout", 1 << 24);
  EXPECT_EQ(packed.rows(), 3000u);
  EXPECT_EQ(packed.row_stride(), 1u);
  const std::string dir = ::testing::TempDir() + "/trial_trace_pack";
  trace.Write(dir, "t", events, "aborted: Read: timeout");
  const std::string csv = Read(dir + "/t.csv"), ev = Read(dir + "/t_events.csv");
  EXPECT_EQ(wire::ZlibDecompress(packed.samples(), 1 << 26), csv);
  EXPECT_EQ(wire::ZlibDecompress(packed.events(), 1 << 26), ev);
  EXPECT_EQ(packed.samples_size(), csv.size());
  EXPECT_EQ(packed.events_size(), ev.size());
  EXPECT_LT(packed.samples().size(), csv.size() / 2);
  EXPECT_NE(ev.find("watchdog"), std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST(TrialTraceTest, PackOverTheCapSendsEveryKthRowAndTheWholeEvents) {
  const sim::ModelParams model;
  const TrialTrace trace = Trace(model, 3000);
  const pb::RobotTrace full = trace.Pack({}, "completed", 1 << 24);
  const std::size_t full_bytes = full.samples().size() + full.events().size();
  const std::size_t cap = full_bytes / 5;
  const pb::RobotTrace capped = trace.Pack({}, "completed", cap);
  EXPECT_LE(capped.samples().size() + capped.events().size(), cap);
  EXPECT_GE(capped.row_stride(), 5u);
  EXPECT_LE(capped.row_stride(), 12u);  // not far more decimated than needed
  const std::string csv = wire::ZlibDecompress(capped.samples(), 1 << 26);
  EXPECT_EQ(csv, trace.SamplesCsv(capped.row_stride()));
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'),
            1 + (3000 + capped.row_stride() - 1) / capped.row_stride());
  EXPECT_EQ(wire::ZlibDecompress(capped.events(), 1 << 20), trace.EventsCsv({}, "completed"));
  // A cap below the events alone: the header and the events, no sample row.
  const pb::RobotTrace tiny = trace.Pack({}, "completed", 10);
  const std::string header = wire::ZlibDecompress(tiny.samples(), 1 << 20);
  EXPECT_EQ(std::count(header.begin(), header.end(), '\n'), 1);
  EXPECT_EQ(tiny.row_stride(), 3000u);
}

}  // namespace
}  // namespace ramone::robot

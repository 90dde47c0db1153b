#include "worker/robot/trial_trace.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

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
  trace.Add(s, u);
  s.time = 0.001;
  trace.Add(s, u);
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
  const std::string ev = Read(dir + "/trial_1_events.csv");
  EXPECT_NE(ev.find("joint limit,1,-2.5"), std::string::npos);
  EXPECT_NE(ev.find("end,-1,0,Read: fault: joint limit; motors off"), std::string::npos);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace ramone::robot

#include "sim/trace_writer.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace ramone::sim {
namespace {

std::vector<std::string> Split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) out.push_back(cell);
  return out;
}

TEST(TraceWriterTest, WritesHeaderAndOneRowPerCall) {
  const std::string path = testing::TempDir() + "trace.csv";
  Simulation sim(ModelParams{});
  {
    TraceWriter trace(path);
    StepReport r;
    trace.Write(sim, r);
    for (int k = 0; k < 3; ++k) {
      r = sim.Step({1.0, 0.0, 0.0, 0.0});
      trace.Write(sim, r);
    }
    trace.Close();
  }
  std::ifstream in(path);
  std::string line;
  std::vector<std::vector<std::string>> rows;
  while (std::getline(in, line)) rows.push_back(Split(line));
  ASSERT_EQ(rows.size(), 5u);
  const auto& header = rows[0];
  EXPECT_EQ(header.front(), "t");
  EXPECT_EQ(header.back(), "illegal");
  // t + 5 bodies x 6 + hip 3 + 4 actuators x 4 + 2 legs x 6 + 3.
  EXPECT_EQ(header.size(), 1u + 30u + 3u + 16u + 16u + 3u);
  for (size_t i = 1; i < rows.size(); ++i) EXPECT_EQ(rows[i].size(), header.size()) << i;
  EXPECT_DOUBLE_EQ(std::stod(rows[4][0]), 3 * sim.params().time_step);
  // The column named u_l0_hip holds the applied torque.
  size_t u_col = 0;
  for (size_t c = 0; c < header.size(); ++c) {
    if (header[c] == "u_l0_hip") u_col = c;
  }
  ASSERT_GT(u_col, 0u);
  EXPECT_DOUBLE_EQ(std::stod(rows[4][u_col]), 1.0);
}

TEST(TraceWriterTest, UnwritablePathThrows) {
  EXPECT_THROW(TraceWriter("/nonexistent-dir/trace.csv"), std::runtime_error);
}

}  // namespace
}  // namespace ramone::sim

// ramone-gait-design as a user runs it: a short search writes a library that loads, records
// its command and is the same for the same seed; bad input exits 2.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include "control/gait_library.h"

namespace {

int Design(const std::string& args) {
  const std::string cmd = std::string(RAMONE_GAIT_DESIGN_BIN) + " " + args + " 2>/dev/null";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(GaitDesignMain, ShortSearchWritesALoadableDeterministicLibrary) {
  const std::string a = ::testing::TempDir() + "design_a.textproto";
  const std::string b = ::testing::TempDir() + "design_b.textproto";
  ASSERT_EQ(Design("--out " + a + " --speeds 0.4,0.5 --evaluations 11 --seed 3"), 0);
  ASSERT_EQ(Design("--out " + b + " --speeds 0.4,0.5 --evaluations 11 --seed 3"), 0);
  const ramone::control::GaitLibrary lib = ramone::control::LoadGaitLibrary(a);
  const ramone::control::GaitLibrary again = ramone::control::LoadGaitLibrary(b);
  ASSERT_EQ(again.gaits().size(), 2u);
  for (int i = 0; i < 2; ++i) {  // everything but generated_by, which names the output file
    EXPECT_EQ(lib.gaits()[i].proto.SerializeAsString(), again.gaits()[i].proto.SerializeAsString());
  }
  ASSERT_EQ(lib.gaits().size(), 2u);
  EXPECT_DOUBLE_EQ(lib.gaits()[0].speed, 0.4);
  EXPECT_DOUBLE_EQ(lib.gaits()[1].speed, 0.5);
  EXPECT_NE(lib.proto().generated_by().find("--seed 3"), std::string::npos);
  // --from keeps the speeds it does not re-run.
  ASSERT_EQ(Design("--out " + b + " --speeds 0.5 --evaluations 11 --seed 4 --from " + a), 0);
  const ramone::control::GaitLibrary merged = ramone::control::LoadGaitLibrary(b);
  ASSERT_EQ(merged.gaits().size(), 2u);
  EXPECT_EQ(merged.gaits()[0].proto.SerializeAsString(), lib.gaits()[0].proto.SerializeAsString());
  EXPECT_NE(merged.proto().generated_by().find("; then "), std::string::npos);
  std::remove(a.c_str());
  std::remove(b.c_str());
}

TEST(GaitDesignMain, BadInputExitsTwo) {
  const std::string out = ::testing::TempDir() + "design_bad.textproto";
  EXPECT_EQ(Design("--out " + out + " --speeds 3.0"), 2);
  EXPECT_EQ(Design("--out " + out + " --speeds fast"), 2);
  EXPECT_EQ(Design("--out " + out + " --evaluations 0"), 2);
  EXPECT_EQ(Design("--out " + out + " --gains 1,2"), 2);
  EXPECT_EQ(Design("--out " + out + " --from no/such/library.textproto"), 2);
  EXPECT_EQ(Design("--speeds 0.4"), 2);
}

}  // namespace

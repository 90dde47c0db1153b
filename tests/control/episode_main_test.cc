// ramone-episode as a user runs it: JSON keys, determinism, exit codes for bad input.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <memory>
#include <regex>
#include <string>

#include <google/protobuf/text_format.h>

#include "control/gait_library.h"

namespace {

struct Output {
  int exit_code = -1;
  std::string out;
};

Output Episode(const std::string& args) {
  const std::string cmd = std::string(RAMONE_EPISODE_BIN) + " " + args + " 2>/dev/null";
  Output r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf{};
  std::size_t n = 0;
  while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

std::string WithoutWallTime(const std::string& json) {
  return std::regex_replace(json, std::regex("\"wall_time\": [0-9.eE+-]+"), "");
}

TEST(EpisodeMain, PrintsOneJsonObjectWithTheKeys) {
  const Output r = Episode("--speed 0.4 --gains hand --duration 2");
  ASSERT_EQ(r.exit_code, 0);
  for (const char* key : {"cost", "fell", "fall_time", "walking", "cot", "mean_speed",
                          "speed_error", "steps", "sim_time", "wall_time"}) {
    EXPECT_NE(r.out.find(std::string("\"") + key + "\": "), std::string::npos) << key;
  }
  EXPECT_EQ(r.out.front(), '{');
  EXPECT_EQ(r.out.find('{', 1), std::string::npos);
  EXPECT_NE(r.out.find("\"sim_time\": 2"), std::string::npos) << r.out;
}

TEST(EpisodeMain, SameInputsGiveBitIdenticalOutput) {
  const Output a = Episode("--speed 0.6 --gains 0.1,0.2,110,130 --duration 3");
  const Output b = Episode("--speed 0.6 --gains 0.1,0.2,110,130 --duration 3");
  ASSERT_EQ(a.exit_code, 0);
  EXPECT_EQ(WithoutWallTime(a.out), WithoutWallTime(b.out));
}

TEST(EpisodeMain, AFallIsAResult) {
  const Output r = Episode("--speed 0.4 --gains 0.1,0.1,0.5,0.5");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("\"fell\": true"), std::string::npos) << r.out;
}

TEST(EpisodeMain, BadInputExitsTwo) {
  for (const char* args :
       {"--speed 0.4 --gains hand --bogus 1", "--speed 0.01 --gains hand", "--speed 2 --gains hand",
        "--speed nan --gains hand", "--speed 0.4 --gains nan,1,1,1",
        "--speed 0.4 --gains 0.1,-0.1,100,100", "--speed 0.4 --gains 1,2,3",
        "--speed 0.4 --gains soft", "--speed 0.4 --gains hand --duration -1", "--gains hand",
        "--speed 0.4"}) {
    EXPECT_EQ(Episode(args).exit_code, 2) << args;
  }
}

std::string Text(const ramone::pb::GaitLibrary& lib) {
  std::string text;
  google::protobuf::TextFormat::PrintToString(lib, &text);
  return text;
}

// A gait library file in the test's temporary directory.
std::string WriteLibrary(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + name;
  FILE* f = std::fopen(path.c_str(), "w");
  if (f) {
    std::fputs(text.c_str(), f);
    std::fclose(f);
  }
  return path;
}

TEST(EpisodeMain, RunsTheGaitLibraryItIsGiven) {
  // The built-in library as a file runs exactly the built-in episode.
  const std::string same =
      WriteLibrary("same_gaits.textproto", Text(ramone::control::DefaultGaitLibrary().proto()));
  const Output a = Episode("--speed 0.4 --gains hand --duration 2");
  const Output b = Episode("--speed 0.4 --gains hand --duration 2 --gait-library " + same);
  ASSERT_EQ(a.exit_code, 0);
  ASSERT_EQ(b.exit_code, 0);
  EXPECT_EQ(WithoutWallTime(a.out), WithoutWallTime(b.out));
  // A library of the 0.3 m/s gait alone: the 0.4 m/s episode runs that gait, not the built-in.
  ramone::pb::GaitLibrary one;
  *one.add_gaits() = ramone::control::DefaultGaitLibrary().ForSpeed(0.3).proto;
  one.mutable_gaits(0)->add_gains(0.1);
  one.mutable_gaits(0)->add_gains(0.1);
  one.mutable_gaits(0)->add_gains(120);
  one.mutable_gaits(0)->add_gains(120);
  const std::string other = WriteLibrary("one_gait.textproto", Text(one));
  const Output c = Episode("--speed 0.4 --gains hand --duration 2 --gait-library " + other);
  ASSERT_EQ(c.exit_code, 0);
  EXPECT_NE(WithoutWallTime(a.out), WithoutWallTime(c.out));
  // --gains library: the gains the library's gait records, here the hand-tuned ones.
  const Output d = Episode("--speed 0.4 --gains library --duration 2 --gait-library " + other);
  ASSERT_EQ(d.exit_code, 0);
  EXPECT_EQ(WithoutWallTime(c.out), WithoutWallTime(d.out));
  // A library without recorded gains, a missing or a bad file: exit 2.
  EXPECT_EQ(Episode("--speed 0.4 --gains library --gait-library " + same).exit_code, 2);
  EXPECT_EQ(Episode("--speed 0.4 --gains hand --gait-library /nonexistent.textproto").exit_code, 2);
  const std::string bad = WriteLibrary("bad_gaits.textproto", "gaits { speed: -1 }\n");
  EXPECT_EQ(Episode("--speed 0.4 --gains hand --gait-library " + bad).exit_code, 2);
  const std::string garbage = WriteLibrary("garbage_gaits.textproto", "gaits { nonsense\n");
  EXPECT_EQ(Episode("--speed 0.4 --gains hand --gait-library " + garbage).exit_code, 2);
}

}  // namespace

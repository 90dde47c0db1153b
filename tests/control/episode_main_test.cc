// ramone-episode as a user runs it: JSON keys, determinism, exit codes for bad input.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <memory>
#include <regex>
#include <string>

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

}  // namespace

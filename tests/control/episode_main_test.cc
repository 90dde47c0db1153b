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

// The committed robust sweep's run directory (docs/robust-sweep): config.textproto with the
// start push (2.5 rad per unit deficit, phase 0.5, up to 0.75 m/s) and results.json.
const std::string kRobustRun = std::string(RAMONE_SOURCE_DIR) + "/docs/robust-sweep";
// Its 0.7 m/s gains as results.json holds them (17 significant digits).
const char* const kRobust07 = "0.10086768424239052,0.07931535582276819,85.52503306109264,"
                              "82.07036301813595";

TEST(EpisodeMain, ARunsBestGainsWalkWithTheRunsOwnEpisodeSettings) {
  // The run's 0.7 m/s gains from standing for 30 s, with its start push: they walk.
  const Output run = Episode("--run " + kRobustRun + " --speed 0.7 --start standing --duration 30");
  ASSERT_EQ(run.exit_code, 0);
  EXPECT_NE(run.out.find("\"walking\": true"), std::string::npos) << run.out;
  // Exactly the episode of the gains copied by hand with the run's three start push options.
  const Output by_hand = Episode(std::string("--speed 0.7 --gains ") + kRobust07 +
                                 " --start standing --duration 30 --start-push 2.5 "
                                 "--start-push-phase 0.5 --start-push-max-speed 0.75");
  ASSERT_EQ(by_hand.exit_code, 0);
  EXPECT_EQ(WithoutWallTime(run.out), WithoutWallTime(by_hand.out));
  // Copied without them, the start push is missed and the robot falls.
  const Output no_push =
      Episode(std::string("--speed 0.7 --gains ") + kRobust07 + " --start standing --duration 30");
  ASSERT_EQ(no_push.exit_code, 0);
  EXPECT_NE(no_push.out.find("\"fell\": true"), std::string::npos) << no_push.out;
}

TEST(EpisodeMain, AnOptionGivenWithRunOverridesItsPart) {
  // --gains over the run's gains, --start-push over its push: the run's other settings stay.
  const Output a = Episode("--run " + kRobustRun + " --speed 0.4 --gains hand --duration 3");
  const Output b = Episode(
      "--speed 0.4 --gains hand --duration 3 --start-push 2.5 --start-push-phase 0.5 "
      "--start-push-max-speed 0.75");
  ASSERT_EQ(a.exit_code, 0);
  EXPECT_EQ(WithoutWallTime(a.out), WithoutWallTime(b.out));
  const Output c =
      Episode("--run " + kRobustRun + " --speed 0.7 --start standing --duration 30 --start-push 0");
  const Output d =
      Episode(std::string("--speed 0.7 --gains ") + kRobust07 + " --start standing --duration 30");
  ASSERT_EQ(c.exit_code, 0);
  EXPECT_EQ(WithoutWallTime(c.out), WithoutWallTime(d.out));
}

TEST(EpisodeMain, ARunWithoutTheSpeedOrAFileExitsTwo) {
  for (const std::string& args :
       {"--run " + kRobustRun + " --speed 0.75", std::string("--run /nonexistent-run --speed 0.7"),
        "--run " + std::string(RAMONE_SOURCE_DIR) + "/docs --speed 0.7",
        "--run " + kRobustRun + " --speed 0.7 --gains 1,2,3"}) {
    EXPECT_EQ(Episode(args).exit_code, 2) << args;
  }
}

}  // namespace

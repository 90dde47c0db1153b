// ramone-episode as a user runs it: JSON keys, determinism, exit codes for bad input.
#include <google/protobuf/text_format.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <regex>
#include <string>
#include <utility>

#include "control/gait_library.h"

namespace {

struct Output {
  int exit_code = -1;
  std::string out;
};

Output Episode(const std::string& args, bool with_stderr = false) {
  const std::string cmd =
      std::string(RAMONE_EPISODE_BIN) + " " + args + (with_stderr ? " 2>&1" : " 2>/dev/null");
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
  for (const char* key : {"cost", "fell", "fall_time", "fall_reason", "walking", "cot",
                          "mean_speed", "speed_error", "steps", "sim_time", "wall_time"}) {
    EXPECT_NE(r.out.find(std::string("\"") + key + "\": "), std::string::npos) << key;
  }
  EXPECT_EQ(r.out.front(), '{');
  EXPECT_EQ(r.out.find('{', 1), std::string::npos);
  EXPECT_NE(r.out.find("\"sim_time\": 2"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"fall_reason\": \"\""), std::string::npos) << r.out;  // it walks
  // A fall names the verdict's reason.
  const Output fall = Episode("--speed 0.4 --gains 0.1,0.1,1,1 --duration 3");
  ASSERT_EQ(fall.exit_code, 0);
  EXPECT_NE(fall.out.find("\"fell\": true"), std::string::npos) << fall.out;
  EXPECT_EQ(fall.out.find("\"fall_reason\": \"\""), std::string::npos) << fall.out;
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
const char* const kRobust07 =
    "0.10086768424239052,0.07931535582276819,85.52503306109264,"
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

// The committed co-design's 0.1 m/s gait (docs/codesign-push-m16), whose orbit slows from 0.2
// m/s at touchdown to 0.05 m/s over the stance foot: from a start at 0.88 of the orbit's speed its
// own start push (the knee) does not carry the hip over the foot, the hip rolls back and the
// main body pitches over backwards before the first touchdown. The start lean (1 rad per unit
// deficit, the main body 0.12 rad further forward at the start) carries it over and it walks.
TEST(EpisodeMain, TheStartLeanCarriesASlowStartOverTheStanceFoot) {
  const std::string run = std::string(RAMONE_SOURCE_DIR) + "/docs/codesign-push-m16";
  const std::string scenario = testing::TempDir() + "/slow_start.textproto";
  {
    std::ofstream f(scenario);
    f << "initial_speed_scale: 0.88\n";
  }
  const std::string common = "--run " + run + " --speed 0.1 --scenario " + scenario;
  const Output plain = Episode(common);
  ASSERT_EQ(plain.exit_code, 0);
  EXPECT_NE(plain.out.find("\"fell\": true"), std::string::npos) << plain.out;
  EXPECT_NE(plain.out.find("\"steps\": 0"), std::string::npos) << plain.out;
  const Output leaned = Episode(common + " --start-lean 1");
  ASSERT_EQ(leaned.exit_code, 0);
  EXPECT_NE(leaned.out.find("\"walking\": true"), std::string::npos) << leaned.out;
}

TEST(EpisodeMain, TheStepRecoveryActsOnTheStepsAfterTheFirst) {
  // codesign-push-lean's gaits name no recovery, so the episode's is theirs: 0 by default.
  const std::string common = "--run " + std::string(RAMONE_SOURCE_DIR) +
                             "/docs/codesign-push-lean --speed 0.1 --duration 3";
  const Output plain = Episode(common);
  const Output off = Episode(common + " --step-recovery 0");
  const Output on = Episode(common + " --step-recovery 1");
  ASSERT_EQ(plain.exit_code, 0);
  ASSERT_EQ(on.exit_code, 0);
  EXPECT_EQ(WithoutWallTime(plain.out), WithoutWallTime(off.out));
  // On the orbit's start each touchdown's speed differs a little from the orbit's: the recovery
  // changes the walk, and it still walks.
  EXPECT_NE(WithoutWallTime(plain.out), WithoutWallTime(on.out));
  EXPECT_NE(on.out.find("\"fell\": false"), std::string::npos) << on.out;
  EXPECT_EQ(Episode(common + " --step-recovery 2.5").exit_code, 2);
}

TEST(EpisodeMain, TheFootPlacementOnThisStepsSpeedChangesTheWalk) {
  // codesign-push-recovery2's job sets no foot placement: its episodes correct on the last step.
  const std::string common = "--run " + std::string(RAMONE_SOURCE_DIR) +
                             "/docs/codesign-push-recovery2 --speed 0.1 --duration 4";
  const Output plain = Episode(common);
  const Output last = Episode(common + " --foot-placement last-step");
  const Output current = Episode(common + " --foot-placement this-step");
  ASSERT_EQ(plain.exit_code, 0);
  ASSERT_EQ(current.exit_code, 0);
  EXPECT_EQ(WithoutWallTime(plain.out), WithoutWallTime(last.out));
  EXPECT_NE(WithoutWallTime(plain.out), WithoutWallTime(current.out));
  EXPECT_NE(current.out.find("\"fell\": false"), std::string::npos) << current.out;
  EXPECT_EQ(Episode(common + " --foot-placement next-step").exit_code, 2);
}

TEST(EpisodeMain, TheRestartStartsAWalkThatRolledBackAgain) {
  // codesign-push-recovery2's 0.1 m/s gait with k_fp 0.3 on this step's speed: a backward push
  // of 0.54 N s at 1.8 s in development scenario 10 (seed 9) rolls the hip back and the walk
  // stalls; with the restart it walks on.
  const std::string common =
      "--run " + std::string(RAMONE_SOURCE_DIR) +
      "/docs/codesign-push-recovery2 --speed 0.1 --validation-scenario 10 --validation-seed 9 "
      "--foot-placement this-step --gains 0.10143566316323369,0.3,416.79951031486019,"
      "137.05843956559806";
  const Output off = Episode(common);
  const Output on = Episode(common + " --restart-max-speed 0.15");
  ASSERT_EQ(off.exit_code, 0);
  ASSERT_EQ(on.exit_code, 0);
  EXPECT_NE(off.out.find("\"fall_reason\": \"stall: no touchdown\""), std::string::npos) << off.out;
  EXPECT_NE(off.out.find("\"restarts\": 0"), std::string::npos) << off.out;
  EXPECT_NE(on.out.find("\"walking\": true"), std::string::npos) << on.out;
  EXPECT_NE(on.out.find("\"restarts\": 1"), std::string::npos) << on.out;
  // Above its maximum speed, none.
  EXPECT_EQ(WithoutWallTime(Episode(common + " --restart-max-speed 0.05").out),
            WithoutWallTime(off.out));
}

TEST(EpisodeMain, TheBuiltInLibraryWithACodesignRunsSettings) {
  // The hand-tuned gains on the built-in library with the co-design run's episode section (its
  // start push, lean and recovery) are that episode without --run.
  const Output a = Episode("--run " + std::string(RAMONE_SOURCE_DIR) +
                           "/docs/codesign-push-recovery2 --speed 0.4 --gains hand "
                           "--gait-library built-in --duration 2");
  const Output b = Episode(
      "--speed 0.4 --gains hand --duration 2 --start-push 2.5 --start-push-phase 0.5 "
      "--start-push-max-speed 0.75 --start-lean 1 --step-recovery 1");
  ASSERT_EQ(a.exit_code, 0);
  EXPECT_EQ(WithoutWallTime(a.out), WithoutWallTime(b.out));
  const Output c = Episode("--run " + std::string(RAMONE_SOURCE_DIR) +
                           "/docs/codesign-push-recovery2 --speed 0.4 --gains hand --duration 2");
  ASSERT_EQ(c.exit_code, 0);
  EXPECT_NE(WithoutWallTime(a.out), WithoutWallTime(c.out));  // the run's own library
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

TEST(EpisodeMain, AValidationScenarioIsTheScenarioItLogsDrawnAgain) {
  // The scenario the log names, given back as --scenario, is the same episode; and it is not the
  // nominal one. (That the drawn set is the run's own, scripts/validation-cases checks against
  // results.json: integration.validation_cases_test.)
  const Output drawn =
      Episode("--run " + kRobustRun + " --speed 0.2 --validation-scenario 3 --duration 3", true);
  ASSERT_EQ(drawn.exit_code, 0) << drawn.out;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(drawn.out, m, std::regex("validation scenario 3: ([^\n]*)")))
      << drawn.out;
  const std::string file = ::testing::TempDir() + "validation_scenario_3.textproto";
  std::ofstream(file) << m[1] << "\n";
  const Output given =
      Episode("--run " + kRobustRun + " --speed 0.2 --scenario " + file + " --duration 3");
  const Output again =
      Episode("--run " + kRobustRun + " --speed 0.2 --validation-scenario 3 --duration 3");
  ASSERT_EQ(given.exit_code, 0);
  EXPECT_EQ(WithoutWallTime(again.out), WithoutWallTime(given.out));
  const Output nominal = Episode("--run " + kRobustRun + " --speed 0.2 --duration 3");
  EXPECT_NE(WithoutWallTime(again.out), WithoutWallTime(nominal.out));
  // Another seed draws another scenario 3 of the same distributions; the run's own seed (1)
  // draws the held-out one; a seed needs the scenario index.
  const Output other = Episode(
      "--run " + kRobustRun + " --speed 0.2 --validation-scenario 3 --validation-seed 7", true);
  ASSERT_EQ(other.exit_code, 0) << other.out;
  ASSERT_TRUE(std::regex_search(other.out, m, std::regex("validation scenario 3: ([^\n]*)")));
  EXPECT_EQ(m[1].str().find("index: 3 "), 0u) << m[1];
  EXPECT_EQ(other.out.find(drawn.out.substr(drawn.out.find("validation scenario 3: "), 200)),
            std::string::npos);
  const Output own =
      Episode("--run " + kRobustRun +
              " --speed 0.2 --validation-scenario 3 --duration 3 --validation-seed 1");
  EXPECT_EQ(WithoutWallTime(own.out), WithoutWallTime(again.out));
  EXPECT_EQ(Episode("--run " + kRobustRun + " --speed 0.2 --validation-seed 7").exit_code, 2);
}

TEST(EpisodeMain, AValidationScenarioNeedsARobustRunAndAnIndexOfItsSet) {
  const std::string scenario = ::testing::TempDir() + "nominal_scenario.textproto";
  std::ofstream(scenario) << "main_body_mass_scale: 1\n";
  const std::pair<std::string, std::string> cases[] = {
      {"--gains hand --validation-scenario 0", "needs --run"},
      {"--run " + kRobustRun + " --validation-scenario 64", "64 is not one of the run's 64"},
      {"--run " + kRobustRun + " --validation-scenario -1", "-1 is not one of"},
      {"--run " + kRobustRun + " --validation-scenario 1 --scenario " + scenario,
       "excludes --scenario"},
      {"--run " + std::string(RAMONE_SOURCE_DIR) + "/docs/paper-sweep --validation-scenario 0",
       "is not a robust job's run"},
      {"--run " + std::string(RAMONE_SOURCE_DIR) +
           "/docs/paper-sweep --validation-scenario 0 --validation-seed 7",
       "is not a robust job's run"},
  };
  for (const auto& [args, word] : cases) {
    const Output r = Episode("--speed 0.4 " + args, true);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.out;
    EXPECT_NE(r.out.find("ramone-episode: --validation-scenario: "), std::string::npos)
        << args << "\n"
        << r.out;
    EXPECT_NE(r.out.find(word), std::string::npos) << args << "\n" << r.out;
  }
}

// A representative sample of the range table's refusals as a user meets them (every field is
// walked in-process by episode_cli_test): exit 2, the field named, nothing written.
TEST(EpisodeMain, OutOfRangeNumbersAndUnreadableFilesExitTwoNamingThem) {
  const std::string dir = testing::TempDir() + "ramone-episode-main-" + std::to_string(getpid());
  std::filesystem::create_directories(dir);
  const auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir + "/" + name) << text;
    return dir + "/" + name;
  };
  const std::string trace = dir + "/trace.csv";
  const std::pair<std::string, std::string> cases[] = {
      {"--params " + write("big.textproto", "time_step: 1e6\n"), "time_step = 1000000"},
      {"--params " + write("tiny.textproto", "time_step: 1e-300\n"), "time_step"},
      {"--params " + write("nan.textproto", "main_body_mass: nan\n"), "main_body_mass = nan"},
      {"--params " + write("inf.textproto", "knee { motor_power: inf }\n"), "knee.motor_power"},
      {"--params " + write("empty.textproto", ""), "sets no field"},
      {"--params " + dir, "is a directory"},
      {"--params /dev/zero", "/dev/zero: is not a regular file"},
      {"--control-period 0.0003", "control_period_s = 0.0003"},
      {"--duration 1e9", "duration_s"},
      {"--speed 1.6", "speed = 1.6"},
      {"--gains 0.1,0.1,120,1e300", "k_knee"},
      {"--gains 0.1,0.1,120,120,", "--gains"},
  };
  for (const auto& [args, word] : cases) {
    // The flags a case does not give itself.
    std::string line = args + " --trace " + trace;
    for (const char* base : {"--speed 0.4", "--gains hand", "--duration 0.5"}) {
      const std::string flag = std::string(base).substr(0, std::string(base).find(' '));
      if (args.find(flag + " ") == std::string::npos) line += std::string(" ") + base;
    }
    const Output r = Episode(line, true);
    EXPECT_EQ(r.exit_code, 2) << line << "\n" << r.out;
    EXPECT_NE(r.out.find(word), std::string::npos) << line << "\n" << r.out;
    EXPECT_FALSE(std::filesystem::exists(trace)) << line << ": wrote its trace";
  }
  // An unwritable trace is bad input as well.
  const Output r = Episode(
      "--speed 0.4 --gains hand --duration 0.5 --trace " + dir + "/missing/trace.csv", true);
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("--trace"), std::string::npos) << r.out;
  std::filesystem::remove_all(dir);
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

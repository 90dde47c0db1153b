// ramone-episode's command line in-process: every bad number through --params, --scenario and
// the episode flags exits as bad input naming the field; files are checked before anything.
#include "control/episode_cli.h"

#include <google/protobuf/text_format.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include "tests/proto/bad_values.h"

namespace ramone::control {
namespace {

namespace fs = std::filesystem;

EpisodeArgs Hand() {
  EpisodeArgs a;
  a.speed = 0.4;
  a.gains = "hand";
  return a;
}

std::string Refusal(const EpisodeArgs& a) {
  try {
    ResolveEpisodeArgs(a, DefaultGaitLibrary());
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

class EpisodeCliTest : public testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("ramone-episode-cli-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Write(const std::string& name, const std::string& text) {
    std::ofstream((dir_ / name).string()) << text;
    return (dir_ / name).string();
  }
  std::string Text(const google::protobuf::Message& m) {
    std::string text;
    google::protobuf::TextFormat::PrintToString(m, &text);
    return text;
  }
  fs::path dir_;
};

TEST_F(EpisodeCliTest, TheDefaultsResolve) {
  const EpisodeSetup s = ResolveEpisodeArgs(Hand(), DefaultGaitLibrary());
  EXPECT_EQ(s.speed, 0.4);
  EXPECT_EQ(s.params.duration_s, 7.0);
  EXPECT_EQ(s.model.time_step, 0.0005);
}

TEST_F(EpisodeCliTest, EveryModelValueOutsideItsRowIsRefusedThroughParams) {
  int checked = 0;
  for (const test::BadValue& bad : test::BadValuesOf(pb::ModelParams::descriptor())) {
    pb::ModelParams m;
    test::SetBadValue(&m, bad);
    EpisodeArgs a = Hand();
    a.params_path = Write("params.textproto", Text(m));
    const std::string what = Refusal(a);
    EXPECT_NE(what.find("--params: " + bad.name + " = "), std::string::npos)
        << bad.name << " " << bad.kind << ": " << what;
    ++checked;
  }
  EXPECT_GT(checked, 100);
}

TEST_F(EpisodeCliTest, EveryScenarioValueOutsideItsRowIsRefused) {
  for (const test::BadValue& bad : test::BadValuesOf(pb::Scenario::descriptor())) {
    pb::Scenario s;
    test::SetBadValue(&s, bad);
    EpisodeArgs a = Hand();
    a.scenario_path = Write("scenario.textproto", Text(s));
    const std::string what = Refusal(a);
    EXPECT_NE(what.find("scenario." + bad.name + " = "), std::string::npos)
        << bad.name << " " << bad.kind << ": " << what;
  }
}

TEST_F(EpisodeCliTest, EveryEpisodeFlagOutsideItsRowIsRefused) {
  const std::pair<const char*, std::function<void(EpisodeArgs*, double)>> flags[] = {
      {"duration_s", [](EpisodeArgs* a, double v) { a->duration = v; }},
      {"control_period_s", [](EpisodeArgs* a, double v) { a->control_period = v; }},
      {"start_push", [](EpisodeArgs* a, double v) { a->start_push = v; }},
      {"start_push_phase", [](EpisodeArgs* a, double v) { a->start_push_phase = v; }},
      {"start_push_max_speed", [](EpisodeArgs* a, double v) { a->start_push_max_speed = v; }},
      {"start_lean", [](EpisodeArgs* a, double v) { a->start_lean = v; }},
      {"step_recovery", [](EpisodeArgs* a, double v) { a->step_recovery = v; }},
      {"foot_placement_max_speed",
       [](EpisodeArgs* a, double v) { a->foot_placement_max_speed = v; }},
      {"restart_max_speed", [](EpisodeArgs* a, double v) { a->restart_max_speed = v; }},
  };
  for (const auto& [field, set] : flags) {
    for (const test::FieldAt& at : test::FieldsOf(pb::EpisodeConfig::descriptor())) {
      if (at.name != field) continue;
      for (const test::BadValue& bad : test::BadValuesOf(at)) {
        EpisodeArgs a = Hand();
        set(&a, bad.value);
        const std::string what = Refusal(a);
        EXPECT_NE(what.find(std::string("episode.") + field + " = "), std::string::npos)
            << field << " " << bad.kind << ": " << what;
      }
    }
  }
  // The speed against the task's row.
  for (double v : {0.04, 1.6, std::nan(""), 1.0 / 0.0}) {
    EpisodeArgs a = Hand();
    a.speed = v;
    EXPECT_NE(Refusal(a).find("--speed: speed = "), std::string::npos) << v;
  }
}

TEST_F(EpisodeCliTest, TheControlPeriodIsAWholeNumberOfTheModelsSteps) {
  EpisodeArgs a = Hand();
  a.control_period = 0.0003;
  EXPECT_NE(Refusal(a).find("--control-period"), std::string::npos) << Refusal(a);
  a.control_period = 0.001;
  EXPECT_EQ(Refusal(a), "");
  a.params_path = Write("step.textproto", "time_step: 0.0003\n");  // 1 ms is 3.33 of its steps
  EXPECT_NE(Refusal(a).find("--control-period"), std::string::npos) << Refusal(a);
  a.params_path.clear();
  a.scenario_path = Write("s.textproto", "time_step: 0.00025\n");
  EXPECT_EQ(Refusal(a), "");  // 4 of the scenario's steps
}

TEST_F(EpisodeCliTest, ParamsMustBeANonEmptyRegularFile) {
  EpisodeArgs a = Hand();
  for (const std::string& path :
       {std::string("/dev/zero"), dir_.string(), Write("empty.textproto", ""),
        Write("comments.textproto", "# nothing\n"), (dir_ / "missing").string()}) {
    a.params_path = path;
    const std::string what = Refusal(a);
    EXPECT_NE(what.find("--params"), std::string::npos) << path << ": " << what;
    EXPECT_NE(what.find(path), std::string::npos) << path << ": " << what;
  }
  a.params_path.clear();
  a.scenario_path = "/dev/zero";
  EXPECT_NE(Refusal(a).find("--scenario: /dev/zero"), std::string::npos) << Refusal(a);
}

TEST_F(EpisodeCliTest, GainsAreFourNumbersWithinTheirLimits) {
  EXPECT_EQ(ParseGains("0.1,0.2,110,130").k_knee, 130.0);
  for (const char* text : {"0.1,0.2,110,130,", ",0.1,0.2,110,130", "0.1,,110,130",
                           "0.1,0.2,110,1e300", "0.1,0.2,110,-1", "4,0.2,110,130",
                           "0.1,0.2,110,nan", "0.1,0.2,110", "0.1,0.2,110,130,1", ""}) {
    EXPECT_THROW(ParseGains(text), std::invalid_argument) << text;
  }
  try {
    ParseGains("0.1,0.2,110,1e300");
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("k_knee"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace ramone::control

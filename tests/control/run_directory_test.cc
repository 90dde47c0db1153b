#include "control/run_directory.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

namespace ramone::control {
namespace {

namespace fs = std::filesystem;

fs::path RunDir(const std::string& config, const std::string& results) {
  const fs::path d = fs::temp_directory_path() / ("ramone_run_dir_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  std::ofstream(d / "config.textproto") << config;
  std::ofstream(d / "results.json") << results;
  return d;
}

constexpr const char* kConfig = R"pb(
  job_id: "r"
  objective: OBJECTIVE_EPISODE
  gait_library: "fnv1a64:0123456789abcdef"
  episode { duration_s: 7 start: START_STANDING control_period_s: 0.001 start_push: 2.5 }
  model { main_body_mass: 7.0 }
)pb";
constexpr const char* kResults = R"({"job_id": "r", "speeds": [
  {"speed": 0.1, "gains": {"k_fc": 0.1, "k_fp": 0.2, "k_hip": 100, "k_knee": 50}, "later": 1},
  {"speed": 0.3, "gains": {"k_fc": 0.3, "k_fp": 0.4, "k_hip": 300, "k_knee": 70}}]})";

std::string Error(const fs::path& dir, double speed) {
  try {
    LoadRunInputs(dir, speed);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(RunDirectoryTest, ReadsTheEpisodeModelLibraryAndTheGainsAtTheSpeed) {
  const fs::path d = RunDir(kConfig, kResults);
  const RunInputs r = LoadRunInputs(d, 0.3);
  EXPECT_EQ(r.speed, 0.3);
  EXPECT_EQ(r.gains.k_fc, 0.3);
  EXPECT_EQ(r.gains.k_fp, 0.4);
  EXPECT_EQ(r.gains.k_hip, 300);
  EXPECT_EQ(r.gains.k_knee, 70);
  EXPECT_EQ(r.episode.start(), pb::START_STANDING);
  EXPECT_EQ(r.episode.control_period_s(), 0.001);
  EXPECT_EQ(r.episode.start_push(), 2.5);
  EXPECT_EQ(r.model.main_body_mass(), 7.0);
  EXPECT_EQ(r.gait_library, "fnv1a64:0123456789abcdef");
  EXPECT_EQ(r.speeds, (std::vector<double>{0.1, 0.3}));
  fs::remove_all(d);
}

TEST(RunDirectoryTest, SaysWhatIsWrong) {
  fs::path d = RunDir(kConfig, kResults);
  const std::string missing = Error(d, 0.2);
  EXPECT_NE(missing.find("no finished speed 0.2"), std::string::npos) << missing;
  EXPECT_NE(missing.find("0.1, 0.3"), std::string::npos) << missing;
  fs::remove_all(d);
  d = RunDir("objective: OBJECTIVE_ROSENBROCK", kResults);
  EXPECT_NE(Error(d, 0.1).find("OBJECTIVE_ROSENBROCK"), std::string::npos);
  fs::remove_all(d);
  d = RunDir(kConfig, R"({"speeds": [{"speed": 0.1, "gains": {"k_fc": 0.1}}]})");
  EXPECT_NE(Error(d, 0.1).find("no gain k_fp"), std::string::npos) << Error(d, 0.1);
  fs::remove_all(d);
  d = RunDir(kConfig, R"({"speeds": [{"speed": 0.1, "gains": {"k_fc": -1, "k_fp": 0.2,
                          "k_hip": 100, "k_knee": 50}}]})");
  EXPECT_NE(Error(d, 0.1).find("the gains at 0.1"), std::string::npos) << Error(d, 0.1);
  fs::remove_all(d);
  d = RunDir("episode { bogus: 1 }", kResults);
  EXPECT_NE(Error(d, 0.1).find("config.textproto"), std::string::npos) << Error(d, 0.1);
  fs::remove_all(d);
  d = RunDir(kConfig, "{not json");
  EXPECT_NE(Error(d, 0.1).find("results.json"), std::string::npos) << Error(d, 0.1);
  fs::remove_all(d);
  EXPECT_NE(Error("/nonexistent-run", 0.1).find("not a directory"), std::string::npos);
}

}  // namespace
}  // namespace ramone::control

// The gait design job end to end: ramone-coordinator runs a short OBJECTIVE_GAIT_DESIGN job and
// ramone-gait-library writes the library it stands for; the library loads, is the same when
// written again, keeps --keep's other speeds; over DDS workers the run is the same; bad input
// exits 2.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "control/gait_library.h"
#include "proto/textproto.h"
#include "tests/proto/test_domain.h"

namespace {

namespace fs = std::filesystem;

int RunBinary(const std::string& bin, const std::string& args, const fs::path& log) {
  const std::string cmd = bin + " " + args + " 2> " + log.string();
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string Slurp(const fs::path& p) {
  std::string text;
  ramone::wire::ReadTextFile(p.string(), &text);
  return text;
}

class GaitLibraryMainTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("ramone_gait_library_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  int Coordinator(const std::string& args) {
    return RunBinary(RAMONE_COORDINATOR_BIN, args, dir_ / "coordinator.log");
  }
  int Writer(const std::string& args) {
    return RunBinary(RAMONE_GAIT_LIBRARY_BIN, args, dir_ / "writer.log");
  }
  fs::path dir_;
};

// Two speeds, a dozen short episodes each: small, but every part of the path.
constexpr const char* kJob = R"pb(
  job_id: "design-test"
  objective: OBJECTIVE_GAIT_DESIGN
  speeds: [ 0.4, 0.5 ]
  cmaes { lambda: 4 }
  stop { max_evaluations: 12 }
  episode { duration_s: 3 }
  speed_overrides {
    speed: 0.5
    gait_design { gains: [ 0.1, 0.2, 120, 120 ] }
  }
)pb";

TEST_F(GaitLibraryMainTest, AShortDesignJobWritesALoadableDeterministicLibrary) {
  std::ofstream(dir_ / "job.textproto") << kJob;
  const fs::path run = dir_ / "run";
  ASSERT_EQ(Coordinator("--config " + (dir_ / "job.textproto").string() + " --out " + run.string() +
                        " --local-threads 2"),
            0)
      << Slurp(dir_ / "coordinator.log");
  // The results name the design of each speed's best.
  const std::string results = Slurp(run / "results.json");
  EXPECT_NE(results.find("\"design\""), std::string::npos);
  EXPECT_NE(results.find("\"step_length\""), std::string::npos);
  EXPECT_NE(Slurp(run / "evaluations.csv").find(",pitch,stance_knee_start,"), std::string::npos);

  // The same job on two ramone-worker processes over loopback DDS: the same results, byte for
  // byte (generations are told in index order whoever evaluates them).
  const fs::path over_dds = dir_ / "dds";
  ASSERT_EQ(Coordinator("--config " + (dir_ / "job.textproto").string() + " --out " +
                        over_dds.string() + " --spawn-workers 2 --domain " +
                        std::to_string(ramone::wire::testing::TestDomain())),
            0)
      << Slurp(dir_ / "coordinator.log");
  EXPECT_EQ(Slurp(over_dds / "results.json"), results);
  EXPECT_EQ(Slurp(over_dds / "evaluations.csv"), Slurp(run / "evaluations.csv"));

  const fs::path a = dir_ / "a.textproto", b = dir_ / "b.textproto";
  ASSERT_EQ(Writer("--run " + run.string() + " --out " + a.string()), 0)
      << Slurp(dir_ / "writer.log");
  ASSERT_EQ(Writer("--run " + run.string() + " --out " + b.string()), 0);
  EXPECT_EQ(Slurp(a), Slurp(b));
  const ramone::control::GaitLibrary lib = ramone::control::LoadGaitLibrary(a.string());
  ASSERT_EQ(lib.gaits().size(), 2u);
  EXPECT_DOUBLE_EQ(lib.gaits()[0].speed, 0.4);
  EXPECT_DOUBLE_EQ(lib.gaits()[1].speed, 0.5);
  for (const auto& g : lib.gaits()) {
    EXPECT_TRUE(g.proto.has_design());
    EXPECT_GT(g.proto.design_cost(), 0.0);
  }
  EXPECT_NE(lib.proto().generated_by().find("design-test"), std::string::npos);

  // --keep: the built-in library's other speeds stay, the run's two are replaced.
  std::ofstream(dir_ / "builtin.textproto")
      << "gaits { "
      << ramone::control::DefaultGaitLibrary().gaits().front().proto.ShortDebugString() << " }\n";
  ASSERT_EQ(Writer("--run " + run.string() + " --out " + b.string() + " --keep " +
                   (dir_ / "builtin.textproto").string()),
            0)
      << Slurp(dir_ / "writer.log");
  const ramone::control::GaitLibrary merged = ramone::control::LoadGaitLibrary(b.string());
  const double kept = ramone::control::DefaultGaitLibrary().gaits().front().speed;
  ASSERT_EQ(merged.gaits().size(), kept == 0.4 || kept == 0.5 ? 2u : 3u);
  EXPECT_DOUBLE_EQ(merged.gaits()[0].speed, kept);
}

TEST_F(GaitLibraryMainTest, BadInputExitsTwo) {
  const fs::path out = dir_ / "out.textproto";
  EXPECT_EQ(Writer("--out " + out.string()), 2);  // no --run
  EXPECT_EQ(Writer("--run " + (dir_ / "none").string() + " --out " + out.string()), 2);
  // A run of another objective.
  std::ofstream(dir_ / "sphere.textproto") << R"pb(
    objective: OBJECTIVE_SPHERE
    speeds: [ 0.4 ]
    search {
      initial: [ 1 ]
      lower: [ 0.1 ]
      upper: [ 2 ]
    }
    stop { max_evaluations: 8 })pb";
  ASSERT_EQ(Coordinator("--config " + (dir_ / "sphere.textproto").string() + " --out " +
                        (dir_ / "sphere").string() + " --local-threads 1"),
            0);
  EXPECT_EQ(Writer("--run " + (dir_ / "sphere").string() + " --out " + out.string()), 2);
  EXPECT_NE(Slurp(dir_ / "writer.log").find("OBJECTIVE_SPHERE"), std::string::npos);
  EXPECT_EQ(Writer("--run " + (dir_ / "sphere").string() + " --out " + out.string() + " --keep " +
                   (dir_ / "no-such.textproto").string()),
            2);
  EXPECT_NE(Slurp(dir_ / "writer.log").find("--keep"), std::string::npos);
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace

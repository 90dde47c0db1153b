// Runs the ramone-coordinator binary: exit codes, the files it writes, --resume.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "proto/textproto.h"

namespace {

namespace fs = std::filesystem;

std::string Slurp(const fs::path& p) {
  std::string text;
  ramone::wire::ReadTextFile(p.string(), &text);
  return text;
}

struct Outcome {
  int rc;
  std::string err;
};

Outcome Coordinator(const std::string& args, const fs::path& dir) {
  const fs::path err = dir / "stderr.txt";
  const std::string cmd = std::string(RAMONE_COORDINATOR_BIN) + " " + args + " 2> " + err.string();
  const int status = std::system(cmd.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, Slurp(err)};
}

class CoordinatorMainTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("ramone_coord_main_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path Write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
    return dir_ / name;
  }
  fs::path dir_;
};

TEST_F(CoordinatorMainTest, BadConfigsExit2NamingTheField) {
  const auto bad = Write("bad.textproto",
                         "objective: OBJECTIVE_SPHERE\ncmaes { sigma0: -1 }\n"
                         "search { initial: [1] lower: [0.1] upper: [2] }\n");
  Outcome r = Coordinator("--config " + bad.string() + " --out " + (dir_ / "o").string(), dir_);
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("cmaes.sigma0"), std::string::npos) << r.err;
  const auto typo = Write("typo.textproto", "sead: 3\n");
  r = Coordinator("--config " + typo.string() + " --out " + (dir_ / "o").string(), dir_);
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("sead"), std::string::npos) << r.err;
  r = Coordinator("--config " + typo.string() + " --local-threads -3", dir_);
  EXPECT_EQ(r.rc, 2);
  r = Coordinator("--resume " + (dir_ / "nothing").string(), dir_);
  EXPECT_NE(r.rc, 0);
}

TEST_F(CoordinatorMainTest, AnalyticJobWritesItsFilesAndResumesToTheSameResults) {
  const auto job = Write("job.textproto", R"pb(
    job_id: "main-test"
    objective: OBJECTIVE_SPHERE
    speeds: [ 0.4, 0.3 ]
    search {
      initial: [ 1, 2, 3 ]
      lower: [ 0.001, 0.001, 0.001 ]
      upper: [ 10, 10, 10 ]
    }
    stop { max_evaluations: 300 target_cost: 1e-6 }
  )pb");
  const fs::path out = dir_ / "out";
  Outcome r = Coordinator(
      "--config " + job.string() + " --out " + out.string() + " --local-threads 2", dir_);
  ASSERT_EQ(r.rc, 0) << r.err;
  for (const char* f : {"config.textproto", "checkpoint.pb", "evaluations.csv", "results.json"}) {
    EXPECT_TRUE(fs::exists(out / f)) << f;
  }
  EXPECT_NE(r.err.find("sigma"), std::string::npos);
  EXPECT_NE(Slurp(out / "config.textproto").find("seed: 1"), std::string::npos);
  const std::string results = Slurp(out / "results.json");
  // Resuming a finished run re-writes the same results; the resolved config is accepted.
  r = Coordinator("--resume " + out.string() + " --config " + (out / "config.textproto").string(),
                  dir_);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(Slurp(out / "results.json"), results);
  // A new run into a directory that holds one is refused, as is a different config on resume.
  r = Coordinator("--config " + job.string() + " --out " + out.string(), dir_);
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("--resume"), std::string::npos) << r.err;
  EXPECT_EQ(Slurp(out / "results.json"), results);
  r = Coordinator(
      "--resume " + out.string() + " --config " + Write("other.textproto", "seed: 9").string(),
      dir_);
  EXPECT_EQ(r.rc, 2);
}

}  // namespace

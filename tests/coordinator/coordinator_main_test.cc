// Runs the ramone-coordinator binary: exit codes, the files it writes, --resume.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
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

// A two-speed analytic job (the sphere) that the tests below run and mutate.
constexpr const char* kSphere = R"pb(
  job_id: "main-test"
  objective: OBJECTIVE_SPHERE
  speeds: [ 0.4, 0.3 ]
  search {
    initial: [ 1, 2, 3 ]
    lower: [ 0.001, 0.001, 0.001 ]
    upper: [ 10, 10, 10 ]
  }
  stop { max_evaluations: 300 target_cost: 1e-6 }
)pb";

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
  const auto job = Write("job.textproto", kSphere);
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

// Every file of a directory, by name.
std::map<std::string, std::string> Snapshot(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::directory_iterator(dir)) files[e.path().filename()] = Slurp(e.path());
  return files;
}

TEST_F(CoordinatorMainTest, BadOptionsAndConfigFilesExit2NamingThem) {
  const std::string job = Write("job.textproto", kSphere).string();
  const std::string out = " --out " + (dir_ / "o").string();
  const std::pair<std::string, std::string> cases[] = {
      {"--config " + dir_.string() + out, "directory"},
      {"--config " + Write("empty.textproto", "").string() + out, "empty"},
      {"--config " + Write("comments.textproto", "# nothing\n").string() + out, "--config"},
      {"--config " + job + out + " --task-timeout nan", "--task-timeout"},
      {"--config " + job + out + " --task-timeout 1e10", "--task-timeout"},
      {"--config " + job + out + " --task-timeout -1", "--task-timeout"},
      {"--config " + job + " --out " + job, "--out"},
      {"--config " + job + " --out " + job + "/sub", "--out"},
      {"--config " +
           Write("lambda.textproto", std::string(kSphere) + "cmaes { lambda: 10000000 }").string() +
           out,
       "cmaes.lambda"},
      {"--config " +
           Write("dur.textproto", std::string(kSphere) + "episode { duration_s: -1 }").string() +
           out,
       "episode.duration_s"},
      {"--config " + Write("id.textproto", std::string(kSphere) + "job_id: \"a/b\"").string() + out,
       "job_id"},
  };
  for (const auto& [args, word] : cases) {
    const Outcome r = Coordinator(args, dir_);
    EXPECT_EQ(r.rc, 2) << args << "\n" << r.err;
    EXPECT_NE(r.err.find(word), std::string::npos) << args << "\n" << r.err;
  }
  EXPECT_FALSE(fs::exists(dir_ / "o" / "checkpoint.pb"));
}

TEST_F(CoordinatorMainTest, DamagedCheckpointsExit2AndLeaveTheRunAlone) {
  const auto job = Write("job.textproto", kSphere);
  const fs::path run = dir_ / "run", other = dir_ / "other";
  ASSERT_EQ(Coordinator(
                "--config " + job.string() + " --out " + run.string() + " --local-threads 1", dir_)
                .rc,
            0);
  const auto other_job = Write("other.textproto", std::string(kSphere) + "seed: 5");
  ASSERT_EQ(Coordinator("--config " + other_job.string() + " --out " + other.string() +
                            " --local-threads 1",
                        dir_)
                .rc,
            0);
  const std::string good = Slurp(run / "checkpoint.pb");
  const std::string damaged[] = {"", good.substr(0, good.size() / 2), good.substr(0, 256),
                                 good.substr(0, 20), Slurp(other / "checkpoint.pb")};
  for (const std::string& bytes : damaged) {
    std::ofstream(run / "checkpoint.pb", std::ios::binary | std::ios::trunc) << bytes;
    const auto before = Snapshot(run);
    const Outcome r = Coordinator("--resume " + run.string() + " --local-threads 1", dir_);
    EXPECT_EQ(r.rc, 2) << bytes.size() << " bytes\n" << r.err;
    EXPECT_NE(r.err.find("checkpoint.pb"), std::string::npos) << r.err;
    EXPECT_EQ(Snapshot(run), before) << bytes.size() << " bytes";
  }
}

}  // namespace

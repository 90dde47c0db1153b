#include "coordinator/checkpoint_store.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "coordinator/durable_file.h"
#include "coordinator/job_config.h"
#include "coordinator/results_writer.h"

namespace ramone::coordinator {
namespace {

pb::SweepCheckpoint State() {
  pb::SweepCheckpoint s;
  s.mutable_config()->set_job_id("store");
  s.set_stage(1);
  s.set_next_task_id(42);
  s.set_csv_bytes(1234);
  return s;
}

TEST(CheckpointStore, BytesDecodeToTheSameState) {
  const std::string bytes = CheckpointBytes(State());
  pb::SweepCheckpoint back;
  EXPECT_EQ(DecodeCheckpoint(bytes, &back), "");
  EXPECT_EQ(back.SerializeAsString(), State().SerializeAsString());
  // The integrity fields are fields of SweepCheckpoint too: the file still parses as one.
  pb::SweepCheckpoint plain;
  EXPECT_TRUE(plain.ParseFromString(bytes));
  EXPECT_EQ(plain.next_task_id(), 42u);
}

TEST(CheckpointStore, DamageIsNamed) {
  const std::string bytes = CheckpointBytes(State());
  pb::SweepCheckpoint out;
  EXPECT_NE(DecodeCheckpoint(bytes.substr(0, 10), &out).find("shorter"), std::string::npos);
  EXPECT_NE(DecodeCheckpoint(bytes.substr(0, bytes.size() - 1), &out).find("truncated"),
            std::string::npos);
  EXPECT_NE(DecodeCheckpoint(bytes + "x", &out).find("appended"), std::string::npos);
  std::string flipped = bytes;
  flipped.back() = static_cast<char>(flipped.back() ^ 1);
  EXPECT_NE(DecodeCheckpoint(flipped, &out).find("checksum"), std::string::npos);
  EXPECT_NE(DecodeCheckpoint(std::string(30, 'a'), &out).find("integrity header"),
            std::string::npos);
}

TEST(CheckpointStore, AMissingCheckpointIsAConfigError) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("ramone-store-" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  EXPECT_THROW(LoadCheckpoint(dir), ConfigError);
  std::filesystem::remove_all(dir);
}

TEST(CheckpointStore, AConfigOfOtherDefaultsIsRefusedNamingTheField) {
  // A checkpoint written by a build that did not resolve stage_start yet.
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("ramone-store-old-" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  pb::JobConfig old = ResolveJobConfig(ParseJobConfig(R"pb(
                                                        objective: OBJECTIVE_SPHERE
                                                        search {
                                                          initial: [ 1, 1 ]
                                                          transform: TRANSFORM_LINEAR
                                                          lower: [ -5, -5 ]
                                                          upper: [ 5, 5 ]
                                                        }
                                                      )pb",
                                                      "old"),
                                       {});
  old.clear_stage_start();
  pb::SweepCheckpoint c;
  *c.mutable_config() = old;
  WriteFileDurably(dir / kCheckpointFile, CheckpointBytes(c));
  WriteFileDurably(dir / kConfigFile, ToTextproto(old));
  try {
    LoadCheckpoint(dir);
    ADD_FAILURE() << "accepted";
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("not a resolved config"), std::string::npos) << what;
    EXPECT_NE(what.find("stage_start"), std::string::npos) << what;
    EXPECT_EQ(what.find("--resume"), what.rfind("--resume")) << what;  // said once
  }
  std::filesystem::remove_all(dir);
}

// A run directory that resumes: a resolved analytic config before its first stage.
std::filesystem::path FreshRun(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("ramone-store-" + name + "-" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const pb::JobConfig job = ResolveJobConfig(
      ParseJobConfig("objective: OBJECTIVE_SPHERE search { initial: [1, 1] transform: "
                     "TRANSFORM_LINEAR lower: [-5, -5] upper: [5, 5] }",
                     "job"),
      {});
  pb::SweepCheckpoint c;
  *c.mutable_config() = job;
  c.set_csv_bytes(CsvHeader(job).size());
  c.set_next_task_id(1);
  WriteFileDurably(dir / kCheckpointFile, CheckpointBytes(c));
  WriteFileDurably(dir / kConfigFile, ToTextproto(job));
  WriteFileDurably(dir / "evaluations.csv", CsvHeader(job));
  return dir;
}

TEST(CheckpointStore, EveryFileOfTheRunMustBeARegularFile) {
  // A link to /dev/zero, a directory or a FIFO in place of each file of the run: refused at
  // once naming the file (never read until memory runs out), and nothing is changed.
  for (const char* file : {kCheckpointFile, kConfigFile, "evaluations.csv"}) {
    for (const char* kind : {"zero", "directory"}) {
      const std::filesystem::path dir = FreshRun("files");
      ASSERT_NO_THROW(LoadCheckpoint(dir));
      std::filesystem::remove(dir / file);
      if (std::string(kind) == "zero") {
        std::filesystem::create_symlink("/dev/zero", dir / file);
      } else {
        std::filesystem::create_directory(dir / file);
      }
      try {
        LoadCheckpoint(dir);
        ADD_FAILURE() << file << " as " << kind << " accepted";
      } catch (const ConfigError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find((dir / file).string()), std::string::npos) << what;
        EXPECT_NE(what.find("not a regular file"), std::string::npos) << what;
      }
      std::filesystem::remove_all(dir);
    }
  }
}

}  // namespace
}  // namespace ramone::coordinator

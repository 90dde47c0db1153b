#include "coordinator/durable_file.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <sstream>

namespace ramone::coordinator {
namespace {

namespace fs = std::filesystem;

std::string Read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class DurableFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("ramone_durable_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(DurableFileTest, ReplacesTheFileWholeAndLeavesNoTemporary) {
  const fs::path p = dir_ / "checkpoint.pb";
  WriteFileDurably(p, std::string("first\0bytes", 11));
  EXPECT_EQ(Read(p), std::string("first\0bytes", 11));
  WriteFileDurably(p, "second");
  EXPECT_EQ(Read(p), "second");
  WriteFileDurably(p, "");
  EXPECT_EQ(Read(p), "");
  EXPECT_FALSE(fs::exists(dir_ / "checkpoint.pb.tmp"));
  EXPECT_NO_THROW(SyncFile(p));
}

TEST_F(DurableFileTest, FailuresNameThePath) {
  try {
    WriteFileDurably(dir_ / "missing" / "x", "bytes");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("missing"), std::string::npos) << e.what();
  }
  EXPECT_THROW(SyncFile(dir_ / "nope"), std::runtime_error);
}

}  // namespace
}  // namespace ramone::coordinator

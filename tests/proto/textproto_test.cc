#include "proto/textproto.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace ramone::wire {
namespace {

namespace fs = std::filesystem;

std::string Refusal(const std::string& path, std::size_t cap = kMaxInputBytes) {
  try {
    ReadInputFile(path, cap);
  } catch (const InputFileError& e) {
    return e.what();
  }
  return "";
}

class ReadInputFileTest : public testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("ramone-input-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

TEST_F(ReadInputFileTest, ReadsARegularFileWhole) {
  std::ofstream(Path("a.textproto")) << "seed: 3\n";
  EXPECT_EQ(ReadInputFile(Path("a.textproto")), "seed: 3\n");
  std::ofstream(Path("empty"));
  EXPECT_EQ(ReadInputFile(Path("empty")), "");  // empty is the caller's to judge
  std::string text;
  EXPECT_TRUE(ReadTextFile(Path("a.textproto"), &text));
  EXPECT_EQ(text, "seed: 3\n");
}

TEST_F(ReadInputFileTest, DevicesDirectoriesAndFifosAreRefusedNamingThePath) {
  EXPECT_NE(Refusal("/dev/zero").find("/dev/zero: is not a regular file"), std::string::npos)
      << Refusal("/dev/zero");
  EXPECT_NE(Refusal(dir_.string()).find("is a directory"), std::string::npos);
  fs::create_symlink("/dev/zero", dir_ / "link");
  EXPECT_NE(Refusal(Path("link")).find(Path("link") + ": is not a regular file"),
            std::string::npos);
  ASSERT_EQ(::mkfifo(Path("fifo").c_str(), 0600), 0);
  EXPECT_NE(Refusal(Path("fifo")).find("not a regular file"), std::string::npos);  // no hang
  EXPECT_NE(Refusal(Path("missing")).find(Path("missing") + ": cannot open"), std::string::npos);
  std::string text = "kept";
  EXPECT_FALSE(ReadTextFile("/dev/zero", &text));
  EXPECT_EQ(text, "kept");
}

TEST_F(ReadInputFileTest, AFileOverTheCapIsRefused) {
  std::ofstream(Path("big")) << std::string(1001, 'x');
  EXPECT_EQ(ReadInputFile(Path("big"), 1001).size(), 1001u);
  const std::string what = Refusal(Path("big"), 1000);
  EXPECT_NE(what.find(Path("big") + ": 1001 bytes, more than the 1000"), std::string::npos) << what;
}

}  // namespace
}  // namespace ramone::wire

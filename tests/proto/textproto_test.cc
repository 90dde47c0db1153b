#include "proto/textproto.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>

#include "proto/task.pb.h"

namespace ramone::wire {
namespace {

namespace fs = std::filesystem;

TEST(Textproto, ParsesAWholeMessage) {
  pb::WorkerStatus s;
  EXPECT_EQ(ParseTextproto("worker_id: \"w-1\"\n# a comment\nslots: 3 backend: BACKEND_SIM\n", &s),
            "");
  EXPECT_EQ(s.worker_id(), "w-1");
  EXPECT_EQ(s.slots(), 3u);
  EXPECT_EQ(s.backend(), pb::BACKEND_SIM);
  // Empty text is a valid, empty message.
  pb::WorkerStatus empty;
  EXPECT_EQ(ParseTextproto("", &empty), "");
  EXPECT_EQ(empty.ByteSizeLong(), 0u);
}

// "line L, column C: what" -> {L, C}; {0, 0} when the error has another form.
std::pair<int, int> Where(const std::string& error) {
  int line = 0, column = 0;
  char colon = 0;
  if (std::sscanf(error.c_str(), "line %d, column %d%c", &line, &column, &colon) != 3 ||
      colon != ':') {
    return {0, 0};
  }
  return {line, column};
}

// The error names where the text is wrong, 1-based (the parser's position in that line: at or
// just past the offending token), and what is wrong there; only the first error.
TEST(Textproto, TheFirstErrorNamesItsLineAndColumn) {
  pb::WorkerStatus s;
  const std::string unknown = ParseTextproto("slots: 1\nbogus: 2\nalso_bogus: 3\n", &s);
  EXPECT_EQ(Where(unknown).first, 2) << unknown;
  EXPECT_GE(Where(unknown).second, 1) << unknown;
  EXPECT_LE(Where(unknown).second, 9) << unknown;  // within "bogus: 2"
  EXPECT_NE(unknown.find("no field named \"bogus\""), std::string::npos) << unknown;
  EXPECT_EQ(unknown.find("also_bogus"), std::string::npos) << unknown;

  const std::string bad_value = ParseTextproto("worker_id: \"a\"\n    slots: -4\n", &s);
  EXPECT_EQ(Where(bad_value).first, 2) << bad_value;
  EXPECT_GE(Where(bad_value).second, 5) << bad_value;  // past the indentation
  EXPECT_LE(Where(bad_value).second, 14) << bad_value;

  const std::string unterminated = ParseTextproto("slots: 2\nworker_id: \"a\n", &s);
  EXPECT_EQ(Where(unterminated).first, 2) << unterminated;
}

TEST(Textproto, ReadsAFileByteForByteAndLeavesTheTextAloneWhenItCannot) {
  const fs::path dir = fs::temp_directory_path() / ("ramone-textproto-" + std::to_string(getpid()));
  fs::create_directories(dir);
  const std::string bytes("slots: 1\n\0\r\n\xff end", 17);
  {
    std::ofstream out(dir / "t.textproto", std::ios::binary);
    out << bytes;
  }
  std::string text = "unchanged";
  ASSERT_TRUE(ReadTextFile((dir / "t.textproto").string(), &text));
  EXPECT_EQ(text, bytes);

  text = "unchanged";
  EXPECT_FALSE(ReadTextFile((dir / "missing.textproto").string(), &text));
  EXPECT_EQ(text, "unchanged");
  fs::remove_all(dir);
}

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

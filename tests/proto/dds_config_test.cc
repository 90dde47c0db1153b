#include "proto/dds_config.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "proto/textproto.h"

namespace ramone::wire {
namespace {

std::string ReadFile(const std::string& path) {
  std::string text;
  wire::ReadTextFile(path, &text);
  return text;
}

TEST(DdsConfig, FindsTheShippedLoopbackConfig) {
  const std::string path = FindLoopbackConfig();
  ASSERT_FALSE(path.empty());
  EXPECT_NE(path.find("deploy/cyclonedds/loopback.xml"), std::string::npos);
}

TEST(DdsConfig, LoopbackConfigBindsOnlyToLoopback) {
  const std::string xml = ReadFile(FindLoopbackConfig());
  EXPECT_NE(xml.find("<NetworkInterface address=\"127.0.0.1\""), std::string::npos);
  EXPECT_NE(xml.find("<AllowMulticast>false</AllowMulticast>"), std::string::npos);
  EXPECT_NE(xml.find("<Peer address=\"127.0.0.1\"/>"), std::string::npos);
  EXPECT_NE(xml.find("<LeaseDuration>2 s</LeaseDuration>"), std::string::npos);
  // Room for 32 processes at least.
  const auto at = xml.find("<MaxAutoParticipantIndex>");
  ASSERT_NE(at, std::string::npos);
  EXPECT_GE(std::stoi(xml.substr(at + std::string("<MaxAutoParticipantIndex>").size())), 32);
}

TEST(DdsConfig, KeepsAnExplicitUri) {
  const std::string layered = "file://" + FindLoopbackConfig() + ",<CycloneDDS/>";
  setenv("CYCLONEDDS_URI", layered.c_str(), 1);
  EXPECT_EQ(UseLoopbackConfigByDefault(), layered);
}

TEST(DdsConfig, RefusesAUriWithoutANetworkConfig) {
  // The security layer alone would leave Cyclone on its built-in default (every interface).
  const std::string secure =
      "file://" +
      (std::filesystem::path(FindLoopbackConfig()).parent_path() / "secure.xml").string();
  setenv("CYCLONEDDS_URI", secure.c_str(), 1);
  EXPECT_THROW(UseLoopbackConfigByDefault(), std::runtime_error);
  setenv("CYCLONEDDS_URI", "file:///somewhere/else.xml", 1);
  EXPECT_THROW(UseLoopbackConfigByDefault(), std::runtime_error);
}

TEST(DdsConfig, SetsTheLoopbackConfigWhenUnset) {
  unsetenv("CYCLONEDDS_URI");
  const std::string uri = UseLoopbackConfigByDefault();
  EXPECT_EQ(uri, "file://" + FindLoopbackConfig());
  ASSERT_NE(std::getenv("CYCLONEDDS_URI"), nullptr);
  EXPECT_EQ(std::string(std::getenv("CYCLONEDDS_URI")), uri);
}

}  // namespace
}  // namespace ramone::wire

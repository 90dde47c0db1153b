#include "proto/dds_config.h"

#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <system_error>
#include <vector>

namespace ramone::wire {

namespace fs = std::filesystem;

std::string FindLoopbackConfig() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  std::vector<fs::path> candidates;
  if (!ec) {
    const fs::path bin = exe.parent_path();
    candidates.push_back(bin / "../../deploy/cyclonedds/loopback.xml");
    candidates.push_back(bin / "../share/ramone-tune/cyclonedds/loopback.xml");
  }
  candidates.push_back(fs::path(RAMONE_SOURCE_DIR) / "deploy/cyclonedds/loopback.xml");
  for (const fs::path& p : candidates) {
    if (fs::is_regular_file(p, ec)) return fs::weakly_canonical(p, ec).string();
  }
  return "";
}

std::string UseLoopbackConfigByDefault() {
  const char* uri = std::getenv("CYCLONEDDS_URI");
  if (uri != nullptr && uri[0] != '\0') return uri;
  const std::string path = FindLoopbackConfig();
  if (path.empty()) {
    throw std::runtime_error(
        "CYCLONEDDS_URI is unset and deploy/cyclonedds/loopback.xml was not found next to the "
        "executable or in the source tree; set CYCLONEDDS_URI=file://PATH/loopback.xml");
  }
  const std::string file_uri = "file://" + path;
  setenv("CYCLONEDDS_URI", file_uri.c_str(), 1);
  return file_uri;
}

}  // namespace ramone::wire

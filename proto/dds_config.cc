#include "proto/dds_config.h"

#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <system_error>
#include <vector>

#include "proto/textproto.h"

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

namespace {

// True when one of the comma-separated sources of a CYCLONEDDS_URI (file://PATH, a bare path,
// or inline XML) holds a <General> section, which is where the network is chosen. A URI whose
// sources hold none (the security layer alone, say) would run on Cyclone's built-in default.
bool NamesANetwork(const std::string& uri) {
  std::stringstream list(uri);
  std::string source;
  while (std::getline(list, source, ',')) {
    const auto first = source.find_first_not_of(" \t\n");
    if (first == std::string::npos) continue;
    source.erase(0, first);
    if (source[0] == '<') {
      if (source.find("<General") != std::string::npos) return true;
      continue;
    }
    const std::string path = source.rfind("file://", 0) == 0 ? source.substr(7) : source;
    // A regular file of bounded size; one that cannot be read names no interface here (Cyclone
    // itself then reports it when the domain is created).
    std::string text;
    if (wire::ReadTextFile(path, &text) && text.find("<General") != std::string::npos) return true;
  }
  return false;
}

}  // namespace

std::string UseLoopbackConfigByDefault() {
  const char* uri = std::getenv("CYCLONEDDS_URI");
  if (uri != nullptr && uri[0] != '\0') {
    if (!NamesANetwork(uri)) {
      throw std::runtime_error(
          std::string("CYCLONEDDS_URI=") + uri +
          " names no network config (no <General> section in any of its sources), so Cyclone "
          "would use its built-in default on every interface; put loopback.xml or cluster.xml "
          "first, e.g. file://PATH/loopback.xml,file://PATH/secure.xml");
    }
    return uri;
  }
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

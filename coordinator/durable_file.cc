#include "coordinator/durable_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace ramone::coordinator {
namespace {

namespace fs = std::filesystem;

[[noreturn]] void Fail(const char* what, const fs::path& path, int err) {
  throw std::runtime_error(std::string("cannot ") + what + " " + path.string() + ": " +
                           std::strerror(err));
}

// Opens, fsyncs and closes; `flags` O_RDONLY for files and O_DIRECTORY for directories.
void Sync(const fs::path& path, int flags) {
  const int fd = ::open(path.c_str(), flags | O_CLOEXEC);
  if (fd < 0) Fail("open", path, errno);
  if (::fsync(fd) != 0) {
    const int err = errno;
    ::close(fd);
    Fail("fsync", path, err);
  }
  ::close(fd);
}

}  // namespace

void WriteFileDurably(const fs::path& path, const std::string& bytes) {
  const fs::path tmp = path.string() + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) Fail("create", tmp, errno);
  std::size_t written = 0;
  while (written < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + written, bytes.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int err = n < 0 ? errno : EIO;
      ::close(fd);
      Fail("write", tmp, err);
    }
    written += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) {
    const int err = errno;
    ::close(fd);
    Fail("fsync", tmp, err);
  }
  if (::close(fd) != 0) Fail("close", tmp, errno);
  if (::rename(tmp.c_str(), path.c_str()) != 0) Fail("rename into", path, errno);
  const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  Sync(dir, O_RDONLY | O_DIRECTORY);
}

void SyncFile(const fs::path& path) { Sync(path, O_RDONLY); }

}  // namespace ramone::coordinator

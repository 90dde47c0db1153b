#include "proto/textproto.h"

#include <fcntl.h>
#include <google/protobuf/io/tokenizer.h>
#include <google/protobuf/text_format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace ramone::wire {
namespace {

// Keeps the first parse error with its position instead of protobuf's log line.
class FirstError final : public google::protobuf::io::ErrorCollector {
 public:
  void AddError(int line, google::protobuf::io::ColumnNumber column,
                const std::string& message) override {
    if (first.empty()) {
      first = "line " + std::to_string(line + 1) + ", column " + std::to_string(column + 1) + ": " +
              message;
    }
  }
  std::string first;
};

}  // namespace

std::string ReadInputFile(const std::string& path, std::size_t max_bytes) {
  const auto fail = [&](const std::string& why) { throw InputFileError(path + ": " + why); };
  // O_NONBLOCK: opening a FIFO must not wait for a writer; it is refused below anyway.
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) fail(std::string("cannot open: ") + std::strerror(errno));
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0) fail(std::string("cannot stat: ") + std::strerror(errno));
  if (!S_ISREG(st.st_mode)) {
    fail(S_ISDIR(st.st_mode) ? "is a directory, not a regular file"
                             : "is not a regular file (a device, FIFO or socket)");
  }
  const auto too_big = [&](std::size_t size) {
    fail(std::to_string(size) + " bytes, more than the " + std::to_string(max_bytes) +
         " an input file may have");
  };
  if (static_cast<std::size_t>(st.st_size) > max_bytes)
    too_big(static_cast<std::size_t>(st.st_size));
  std::string text;
  text.reserve(static_cast<std::size_t>(st.st_size));
  char buffer[65536];
  for (;;) {
    const ssize_t n = ::read(fd, buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) fail(std::string("cannot read: ") + std::strerror(errno));
    if (n == 0) break;
    if (text.size() + static_cast<std::size_t>(n) > max_bytes)
      too_big(text.size() + static_cast<std::size_t>(n));
    text.append(buffer, static_cast<std::size_t>(n));
  }
  return text;
}

bool ReadTextFile(const std::string& path, std::string* text) {
  try {
    *text = ReadInputFile(path);
    return true;
  } catch (const InputFileError&) {
    return false;
  }
}

std::string ParseTextproto(const std::string& text, google::protobuf::Message* message) {
  FirstError errors;
  google::protobuf::TextFormat::Parser parser;
  parser.RecordErrorsTo(&errors);
  if (parser.ParseFromString(text, message)) return "";
  return errors.first.empty() ? "parse error" : errors.first;
}

}  // namespace ramone::wire

#pragma once

#include <google/protobuf/message.h>

#include <cstddef>
#include <stdexcept>
#include <string>

namespace ramone::wire {

// An input file the programs cannot take (what() names the path and why). Bad input: exit 2.
class InputFileError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// The size caps of input files: configs, model params, scenarios and gait libraries; a run
// directory's checkpoint.pb and evaluations.csv (a long sweep's CSV is tens of MiB).
inline constexpr std::size_t kMaxInputBytes = std::size_t{16} << 20;   // 16 MiB
inline constexpr std::size_t kMaxRunFileBytes = std::size_t{1} << 30;  // 1 GiB

// The one way the programs read a file: it must be a regular file (after symlinks; a
// directory, /dev/zero or a FIFO is refused) of at most `max_bytes`, checked on the opened file
// and again while reading (a file that grows past the cap is refused, not read on). Throws
// InputFileError "PATH: is a directory, not a regular file", "PATH: 20000000 bytes, more than
// the 16777216 an input may have", "PATH: cannot open: No such file or directory".
std::string ReadInputFile(const std::string& path, std::size_t max_bytes = kMaxInputBytes);

// ReadInputFile that reports failure as false (and leaves *text alone) instead of throwing.
bool ReadTextFile(const std::string& path, std::string* text);

// Parses textproto `text` into *message. Returns an empty string on success, else the first
// error as "line L, column C: what" (1-based), so a bad config names where it is wrong.
std::string ParseTextproto(const std::string& text, google::protobuf::Message* message);

}  // namespace ramone::wire

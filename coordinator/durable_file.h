#pragma once

#include <filesystem>
#include <string>

namespace ramone::coordinator {

// Files that survive a crash or a power cut in a known state.
//
// WriteFileDurably writes `bytes` to `path` + ".tmp", fsyncs it, renames it over `path` and
// fsyncs the directory, so after any crash `path` holds either its old or its new content,
// complete. SyncFile fsyncs an existing file (an appended log before a checkpoint that refers
// to its length). Both throw std::runtime_error naming the path and the system's reason.
void WriteFileDurably(const std::filesystem::path& path, const std::string& bytes);
void SyncFile(const std::filesystem::path& path);

}  // namespace ramone::coordinator

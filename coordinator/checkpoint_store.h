#pragma once

#include <filesystem>
#include <string>

#include "proto/checkpoint.pb.h"

namespace ramone::coordinator {

// The run directory's checkpoint and the resolved config beside it.
inline constexpr const char* kCheckpointFile = "checkpoint.pb";
inline constexpr const char* kConfigFile = "config.textproto";

// The bytes of checkpoint.pb for a state: the integrity fields (the body's length and FNV-1a 64
// hash, SweepCheckpoint fields 30 and 31 on the wire), then the body.
std::string CheckpointBytes(const pb::SweepCheckpoint& state);

// Parses checkpoint.pb's bytes into *out; returns an empty string, or what is wrong (short,
// no integrity header, truncated or appended to, checksum mismatch, does not parse).
std::string DecodeCheckpoint(const std::string& file, pb::SweepCheckpoint* out);

// Reads DIR/checkpoint.pb and checks it against the run before anything is touched: its config
// is the run's config.textproto and a resolved config, its stages and CMA-ES state belong to
// that config, and evaluations.csv holds the header and the rows of task ids 1 ... up to the
// checkpoint's length. Throws ConfigError ("--resume: ...; nothing was changed") naming what
// is wrong.
pb::SweepCheckpoint LoadCheckpoint(const std::filesystem::path& dir);

}  // namespace ramone::coordinator

#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace ramone::wire {

// zlib (RFC 1950: deflate with a header and an Adler-32 checksum) for what travels in a bytes
// field, such as a robot trial's trace (pb::RobotTrace).

// `data` compressed at zlib's default level.
std::string ZlibCompress(std::string_view data);

// The bytes `data` decompresses to. Throws std::runtime_error when `data` is not one whole zlib
// stream (corrupt, truncated, trailing bytes, a bad checksum) or would decompress to more than
// max_size bytes (nothing larger is ever allocated).
std::string ZlibDecompress(std::string_view data, std::size_t max_size);

}  // namespace ramone::wire

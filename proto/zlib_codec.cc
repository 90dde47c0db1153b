#include "proto/zlib_codec.h"

#include <zlib.h>

#include <algorithm>
#include <limits>
#include <stdexcept>

namespace ramone::wire {
namespace {

constexpr std::size_t kChunk = 1 << 16;

// zlib counts in uInt: feed and drain in pieces that fit.
uInt Piece(std::size_t n) {
  return static_cast<uInt>(std::min<std::size_t>(n, std::numeric_limits<uInt>::max()));
}

}  // namespace

std::string ZlibCompress(std::string_view data) {
  z_stream z{};
  if (deflateInit(&z, Z_DEFAULT_COMPRESSION) != Z_OK) {
    throw std::runtime_error("zlib: deflateInit failed");
  }
  std::string out;
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
  std::size_t left = data.size();
  int rc = Z_OK;
  char buf[kChunk];
  do {
    if (z.avail_in == 0 && left > 0) {
      z.avail_in = Piece(left);
      left -= z.avail_in;
    }
    z.next_out = reinterpret_cast<Bytef*>(buf);
    z.avail_out = kChunk;
    rc = deflate(&z, left == 0 ? Z_FINISH : Z_NO_FLUSH);
    out.append(buf, kChunk - z.avail_out);
  } while (rc == Z_OK || rc == Z_BUF_ERROR);
  deflateEnd(&z);
  if (rc != Z_STREAM_END) throw std::runtime_error("zlib: deflate failed");
  return out;
}

std::string ZlibDecompress(std::string_view data, std::size_t max_size) {
  z_stream z{};
  if (inflateInit(&z) != Z_OK) throw std::runtime_error("zlib: inflateInit failed");
  std::string out;
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
  std::size_t left = data.size();
  int rc = Z_OK;
  char buf[kChunk];
  while (true) {
    if (z.avail_in == 0 && left > 0) {
      z.avail_in = Piece(left);
      left -= z.avail_in;
    }
    z.next_out = reinterpret_cast<Bytef*>(buf);
    z.avail_out = kChunk;
    rc = inflate(&z, Z_NO_FLUSH);
    const std::size_t got = kChunk - z.avail_out;
    if (rc != Z_OK && rc != Z_STREAM_END && !(rc == Z_BUF_ERROR && got > 0)) break;
    if (out.size() + got > max_size) {
      inflateEnd(&z);
      throw std::runtime_error("zlib: the data decompresses to more than " +
                               std::to_string(max_size) + " bytes");
    }
    out.append(buf, got);
    if (rc == Z_STREAM_END) break;
    if (got == 0 && z.avail_in == 0 && left == 0) {
      rc = Z_BUF_ERROR;  // input ended before the stream did
      break;
    }
  }
  const bool trailing = z.avail_in > 0 || left > 0;
  inflateEnd(&z);
  if (rc != Z_STREAM_END) {
    throw std::runtime_error(rc == Z_BUF_ERROR ? "zlib: the data is truncated"
                                               : "zlib: the data is not a valid zlib stream");
  }
  if (trailing) throw std::runtime_error("zlib: bytes after the end of the zlib stream");
  return out;
}

}  // namespace ramone::wire

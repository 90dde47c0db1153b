#include "proto/zlib_codec.h"

#include <gtest/gtest.h>

#include <random>
#include <stdexcept>
#include <string>

namespace ramone::wire {
namespace {

// A CSV-like text of about `rows` lines of numbers.
std::string CsvText(int rows) {
  std::string s = "t,x,y\n";
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < rows; ++i) {
    s += std::to_string(i * 0.001) + "," + std::to_string(u(rng)) + "," + std::to_string(u(rng)) +
         "\n";
  }
  return s;
}

TEST(ZlibCodec, RoundTripsAndCompressesText) {
  for (const std::string& text : {std::string(), std::string("a"), CsvText(20000)}) {
    const std::string z = ZlibCompress(text);
    EXPECT_EQ(ZlibDecompress(z, text.size()), text);
  }
  const std::string big = CsvText(20000);  // larger than the codec's 64 KiB chunks
  EXPECT_LT(ZlibCompress(big).size(), big.size() / 2);
}

TEST(ZlibCodec, RefusesMoreThanTheLimit) {
  const std::string text(100000, 'x');
  const std::string z = ZlibCompress(text);
  EXPECT_EQ(ZlibDecompress(z, 100000), text);
  EXPECT_THROW(ZlibDecompress(z, 99999), std::runtime_error);
}

TEST(ZlibCodec, RefusesCorruptTruncatedAndTrailingData) {
  const std::string text = CsvText(2000);
  const std::string z = ZlibCompress(text);
  EXPECT_THROW(ZlibDecompress("not zlib at all", 1 << 20), std::runtime_error);
  EXPECT_THROW(ZlibDecompress(z.substr(0, z.size() / 2), 1 << 20), std::runtime_error);
  EXPECT_THROW(ZlibDecompress(z.substr(0, z.size() - 1), 1 << 20), std::runtime_error);
  EXPECT_THROW(ZlibDecompress(z + "x", 1 << 20), std::runtime_error);
  std::string flipped = z;
  flipped[flipped.size() / 2] = static_cast<char>(flipped[flipped.size() / 2] ^ 0x55);
  EXPECT_THROW(ZlibDecompress(flipped, 1 << 20), std::runtime_error);
  EXPECT_THROW(ZlibDecompress("", 1 << 20), std::runtime_error);
}

}  // namespace
}  // namespace ramone::wire

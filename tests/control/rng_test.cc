#include "control/rng.h"

#include <gtest/gtest.h>

#include <cmath>

namespace ramone::control {
namespace {

TEST(RngTest, XoshiroReferenceSequence) {
  // xoshiro256** from state {1, 2, 3, 4} (reference implementation's output).
  Rng rng(Rng::State{{1, 2, 3, 4}, false, 0.0});
  EXPECT_EQ(rng.Next(), 11520u);
  EXPECT_EQ(rng.Next(), 0u);
  EXPECT_EQ(rng.Next(), 1509978240u);
  EXPECT_EQ(rng.Next(), 1215971899390074240u);
}

TEST(RngTest, SeedingThroughSplitMix64) {
  // splitmix64 from 0 yields 0xe220a8397b1dcdaf first.
  Rng rng(0);
  EXPECT_EQ(rng.state().s[0], 0xe220a8397b1dcdafULL);
}

TEST(RngTest, NormalMomentsAndRestoredStream) {
  Rng rng(7);
  double sum = 0, sum2 = 0, sum4 = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double z = rng.Normal();
    sum += z;
    sum2 += z * z;
    sum4 += z * z * z * z;
  }
  EXPECT_NEAR(sum / n, 0.0, 0.01);
  EXPECT_NEAR(sum2 / n, 1.0, 0.015);
  EXPECT_NEAR(sum4 / n, 3.0, 0.06);

  // A state copied mid-pair (spare pending) continues identically.
  rng.Normal();
  ASSERT_TRUE(rng.state().has_spare);
  Rng copy(rng.state());
  for (int i = 0; i < 10; ++i) EXPECT_EQ(rng.Normal(), copy.Normal());
}

TEST(RngTest, SplitMixStreamIsTheSplitMix64SequenceWithPairsSecondFirst) {
  // The words are splitmix64's from the seed (from 0: 0xe220a8397b1dcdaf first).
  SplitMixStream words(0);
  EXPECT_EQ(words.Next(), 0xe220a8397b1dcdafULL);

  // Normal(): each polar pair over the same uniforms, second deviate first.
  SplitMixStream stream(42), uniforms(42);
  for (int i = 0; i < 50; ++i) {
    const auto [first, second] = PolarNormalPair([&] { return uniforms.Uniform(); });
    EXPECT_EQ(stream.Normal(), second) << i;
    EXPECT_EQ(stream.Normal(), first) << i;
  }
}

TEST(RngTest, UniformInUnitInterval) {
  Rng rng(3);
  double lo = 1, hi = 0;
  for (int i = 0; i < 10000; ++i) {
    const double u = rng.Uniform();
    lo = std::min(lo, u);
    hi = std::max(hi, u);
  }
  EXPECT_GE(lo, 0.0);
  EXPECT_LT(hi, 1.0);
  EXPECT_LT(lo, 0.001);
  EXPECT_GT(hi, 0.999);
}

}  // namespace
}  // namespace ramone::control

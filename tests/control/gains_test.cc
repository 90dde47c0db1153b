#include "control/gains.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace ramone::control {
namespace {

TEST(Gains, HandTunedAreValidAndBadGainsAreRefused) {
  EXPECT_NO_THROW(ValidateGains(HandTunedGains()));
  try {
    ValidateGains({0.1, -1.0, 100.0, 100.0});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("k_fp"), std::string::npos);
  }
  EXPECT_THROW(ValidateGains({0.1, 0.1, std::nan(""), 100.0}), std::invalid_argument);
  const GainArray values = GainValues({1, 2, 3, 4});
  const Gains back = GainsFromValues(values);
  EXPECT_EQ(back.k_fc, 1);
  EXPECT_EQ(back.k_knee, 4);
}

TEST(Gains, OneTableGivesTheNamesAndTheOrder) {
  ASSERT_EQ(kGainCount, 4);
  EXPECT_EQ(kGainFields[0].name, "k_fc");
  EXPECT_EQ(kGainFields[1].name, "k_fp");
  EXPECT_EQ(kGainFields[2].name, "k_hip");
  EXPECT_EQ(kGainFields[3].name, "k_knee");
  const Gains g{0.5, 0.25, 80.0, 90.0};
  const GainArray v = GainValues(g);
  EXPECT_EQ(v, (GainArray{0.5, 0.25, 80.0, 90.0}));
  for (int i = 0; i < kGainCount; ++i) EXPECT_EQ(g.*kGainFields[i].member, v[i]) << i;
  EXPECT_THROW(GainsFromValues(std::vector<double>{1.0, 2.0, 3.0}), std::invalid_argument);
  EXPECT_THROW(GainsFromValues(std::vector<double>(5, 1.0)), std::invalid_argument);
}

}  // namespace
}  // namespace ramone::control

#include "control/bezier.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace ramone::control {
namespace {

TEST(Bezier, EndPointsAndEndSlopes) {
  const std::array<double, 5> c{0.3, -0.2, 1.0, 0.5, -0.4};
  const Bezier b(c);
  EXPECT_EQ(b.degree(), 4u);
  EXPECT_DOUBLE_EQ(b.Value(0.0), 0.3);
  EXPECT_DOUBLE_EQ(b.Value(1.0), -0.4);
  EXPECT_NEAR(b.Derivative(0.0), 4.0 * (-0.2 - 0.3), 1e-12);
  EXPECT_NEAR(b.Derivative(1.0), 4.0 * (-0.4 - 0.5), 1e-12);
}

TEST(Bezier, MatchesBernsteinSumAndFiniteDifferences) {
  const std::array<double, 7> c{0.1, 0.7, -0.3, 0.2, 0.9, -0.5, 0.4};
  const Bezier b(c);
  for (double s = 0.05; s < 1.0; s += 0.1) {
    double sum = 0.0;
    for (int i = 0; i <= 6; ++i) {
      const double binom = std::tgamma(7.0) / (std::tgamma(i + 1.0) * std::tgamma(7.0 - i));
      sum += c[i] * binom * std::pow(s, i) * std::pow(1.0 - s, 6 - i);
    }
    EXPECT_NEAR(b.Value(s), sum, 1e-12) << "s=" << s;
    const double h = 1e-6;
    EXPECT_NEAR(b.Derivative(s), (b.Value(s + h) - b.Value(s - h)) / (2 * h), 1e-6) << "s=" << s;
  }
}

TEST(Bezier, LinearCurveIsLinear) {
  const std::array<double, 2> c{-1.0, 3.0};
  const Bezier b(c);
  EXPECT_DOUBLE_EQ(b.Value(0.25), 0.0);
  EXPECT_DOUBLE_EQ(b.Derivative(0.6), 4.0);
}

TEST(Bezier, ClampsOutsideTheStep) {
  const std::array<double, 3> c{1.0, 2.0, 5.0};
  const Bezier b(c);
  EXPECT_DOUBLE_EQ(b.Value(-0.5), 1.0);
  EXPECT_DOUBLE_EQ(b.Value(1.5), 5.0);
  EXPECT_DOUBLE_EQ(b.Derivative(1.5), 0.0);
  EXPECT_DOUBLE_EQ(b.Derivative(-0.1), 0.0);
}

TEST(Bezier, RefusesBadSizes) {
  const std::vector<double> one{1.0};
  const std::vector<double> many(Bezier::kMaxDegree + 2, 0.0);
  EXPECT_THROW(Bezier{one}, std::invalid_argument);
  EXPECT_THROW(Bezier{many}, std::invalid_argument);
}

}  // namespace
}  // namespace ramone::control

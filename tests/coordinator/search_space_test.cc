#include "coordinator/search_space.h"

#include <gtest/gtest.h>

#include <cmath>

namespace ramone::coordinator {
namespace {

pb::SearchSpace Box(pb::SearchTransform t) {
  pb::SearchSpace c;
  c.set_transform(t);
  for (double v : {1.0, 10.0}) c.add_lower(v);
  for (double v : {100.0, 1000.0}) c.add_upper(v);
  for (double v : {10.0, 100.0}) c.add_initial(v);
  return c;
}

TEST(SearchSpaceTest, LogRoundTripAndEqualRelativeSteps) {
  SearchSpace s(Box(pb::TRANSFORM_LOG));
  const Eigen::VectorXd x = s.ToSearch(s.initial());
  EXPECT_NEAR(x[0], std::log(10.0), 1e-15);
  EXPECT_NEAR(x[1], std::log(100.0), 1e-15);
  const Eigen::VectorXd k = s.ToNatural(x);
  EXPECT_NEAR(k[0], 10.0, 1e-12);
  EXPECT_NEAR(k[1], 100.0, 1e-12);
  // One unit step of 0.1 in both coordinates scales both gains by e^0.1.
  const Eigen::VectorXd k2 = s.ToNatural(x.array() + 0.1);
  EXPECT_NEAR(k2[0] / k[0], std::exp(0.1), 1e-12);
  EXPECT_NEAR(k2[1] / k[1], std::exp(0.1), 1e-12);
  EXPECT_EQ(s.Penalty(x), 0.0);
}

pb::SearchSpace PenaltyBox(pb::SearchTransform t) {
  pb::SearchSpace c = Box(t);
  c.set_bound_handling(pb::BOUND_PENALTY);
  c.set_bound_penalty(1e4);
  return c;
}

TEST(SearchSpaceTest, OutsideIsClippedAndPenalised) {
  SearchSpace s(PenaltyBox(pb::TRANSFORM_LOG));
  Eigen::VectorXd x(2);
  x << std::log(1000.0), std::log(1.0);  // above the first upper, below the second lower
  const Eigen::VectorXd k = s.ToNatural(x);
  EXPECT_DOUBLE_EQ(k[0], 100.0);
  EXPECT_DOUBLE_EQ(k[1], 10.0);
  const double d2 = std::pow(std::log(10.0), 2) * 2;
  EXPECT_NEAR(s.Penalty(x), 1e4 * d2, 1e-6);
}

pb::SearchSpace ReflectBox(pb::SearchTransform t) {
  pb::SearchSpace c = Box(t);
  c.set_bound_handling(pb::BOUND_REFLECT);
  return c;
}

TEST(SearchSpaceTest, TransformIsPycmasBoundTransform) {
  // Box [0, 1] (margins 0.05 and 0.1): the identity in [0.05, 0.9], quadratic near the bounds.
  pb::SearchSpace c;
  c.set_transform(pb::TRANSFORM_LINEAR);
  c.add_lower(0.0);
  c.add_upper(1.0);
  c.add_initial(0.5);
  SearchSpace s(c);
  ASSERT_EQ(s.handling(), pb::BOUND_TRANSFORM);
  const auto b = [&](double v) { return s.IntoBox(Eigen::VectorXd::Constant(1, v))[0]; };
  EXPECT_EQ(b(0.5), 0.5);
  EXPECT_EQ(b(0.05), 0.05);
  EXPECT_EQ(b(0.9), 0.9);
  EXPECT_NEAR(b(-0.05), 0.0, 1e-15);              // lo - a_l maps onto the bound
  EXPECT_NEAR(b(0.0), 0.05 * 0.05 / 0.2, 1e-15);  // (x - lo + a_l)^2 / (4 a_l)
  EXPECT_NEAR(b(-0.1), b(0.0), 1e-15);            // mirrored at lo - a_l
  EXPECT_NEAR(b(1.1), 1.0, 1e-15);                // hi + a_u
  EXPECT_NEAR(b(1.0), 1.0 - 0.1 * 0.1 / 0.4, 1e-15);
  EXPECT_NEAR(b(0.3 + 2 * (1 + 0.15)), 0.3, 1e-12);  // periodic
  // Differentiable at the joins: the slope is 1 on both sides of lo + a_l.
  EXPECT_NEAR((b(0.05 + 1e-7) - b(0.05 - 1e-7)) / 2e-7, 1.0, 1e-6);
  for (double v = -5; v < 5; v += 0.013) {
    EXPECT_GE(b(v), 0.0);
    EXPECT_LE(b(v), 1.0);
    const double y = b(v);
    EXPECT_NEAR(s.IntoBox(s.FromBox(Eigen::VectorXd::Constant(1, y)))[0], y, 1e-12);
  }
  EXPECT_EQ(s.Penalty(Eigen::VectorXd::Constant(1, 7.0)), 0.0);
  EXPECT_NEAR(s.FromBox(Eigen::VectorXd::Constant(1, 0.0))[0], -0.05, 1e-15);
}

TEST(SearchSpaceTest, ReflectMirrorsIntoTheBoxWithoutPenalty) {
  SearchSpace s(ReflectBox(pb::TRANSFORM_LINEAR));  // box [1, 100] x [10, 1000]
  ASSERT_EQ(s.handling(), pb::BOUND_REFLECT);
  Eigen::VectorXd x(2);
  x << 50.0, 500.0;
  EXPECT_EQ(s.IntoBox(x), x);  // the identity inside, exactly
  x << 110.0, 5.0;             // 10 above the upper, 5 below the lower
  EXPECT_DOUBLE_EQ(s.IntoBox(x)[0], 90.0);
  EXPECT_DOUBLE_EQ(s.IntoBox(x)[1], 15.0);
  EXPECT_EQ(s.Penalty(x), 0.0);
  x << 1.0 + 2 * 99.0 + 3.0, 10.0 - 2 * 990.0 - 4.0;  // a full period away: periodic
  EXPECT_NEAR(s.IntoBox(x)[0], 4.0, 1e-9);
  EXPECT_NEAR(s.IntoBox(x)[1], 14.0, 1e-9);
  x << 1.0 + 99.0 + 30.0, 10.0;  // past the upper by 30 counts back from it
  EXPECT_NEAR(s.IntoBox(x)[0], 70.0, 1e-9);
  // Every image lies in the box and the map is continuous across the bound.
  for (double v = -500; v < 500; v += 0.37) {
    Eigen::VectorXd y(2);
    y << v, v * 7;
    const Eigen::VectorXd b = s.IntoBox(y);
    EXPECT_GE(b[0], 1.0);
    EXPECT_LE(b[0], 100.0);
    EXPECT_GE(b[1], 10.0);
    EXPECT_LE(b[1], 1000.0);
  }
  Eigen::VectorXd below(2), above(2);
  below << 100.0 - 1e-9, 500.0;
  above << 100.0 + 1e-9, 500.0;
  EXPECT_NEAR(s.IntoBox(below)[0], s.IntoBox(above)[0], 1e-8);
}

TEST(SearchSpaceTest, LogReflectKeepsGainsInTheBox) {
  SearchSpace s(ReflectBox(pb::TRANSFORM_LOG));
  Eigen::VectorXd x(2);
  x << std::log(1000.0), std::log(1.0);  // a decade above 100 and below 10
  const Eigen::VectorXd k = s.ToNatural(x);
  EXPECT_NEAR(k[0], 10.0, 1e-9);  // ln 100 - (ln 1000 - ln 100)
  EXPECT_NEAR(k[1], 100.0, 1e-9);
  EXPECT_EQ(s.Penalty(x), 0.0);
}

TEST(SearchSpaceTest, LinearTransform) {
  SearchSpace s(PenaltyBox(pb::TRANSFORM_LINEAR));
  EXPECT_EQ(s.ToSearch(s.initial()), s.initial());
  Eigen::VectorXd x(2);
  x << 200.0, 50.0;
  EXPECT_EQ(s.ToNatural(x)[0], 100.0);
  EXPECT_EQ(s.ToNatural(x)[1], 50.0);
  EXPECT_DOUBLE_EQ(s.Penalty(x), 1e4 * 100.0 * 100.0);
}

void ExpectFieldError(const pb::SearchSpace& c, const std::string& field) {
  try {
    SearchSpace s(c);
    FAIL() << "expected an error naming " << field;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
  }
}

TEST(SearchSpaceTest, BadBoxesNameTheField) {
  pb::SearchSpace c = Box(pb::TRANSFORM_LOG);
  c.set_lower(0, 0.0);
  ExpectFieldError(c, "search.lower[0]");
  c = Box(pb::TRANSFORM_LOG);
  c.set_upper(1, 5.0);
  ExpectFieldError(c, "search.upper[1]");
  c = Box(pb::TRANSFORM_LOG);
  c.set_initial(1, 5000.0);
  ExpectFieldError(c, "search.initial[1]");
  c = Box(pb::TRANSFORM_LOG);
  c.add_upper(3.0);
  ExpectFieldError(c, "search.upper");
  c = PenaltyBox(pb::TRANSFORM_LOG);
  c.set_bound_penalty(-1);
  ExpectFieldError(c, "search.bound_penalty");
  c.set_bound_penalty(0);  // no penalty: the mean would drift out of the box unopposed
  ExpectFieldError(c, "search.bound_penalty");
  c.set_bound_penalty(std::nan(""));
  ExpectFieldError(c, "search.bound_penalty");
  c.clear_bound_penalty();
  ExpectFieldError(c, "search.bound_penalty");
  c = Box(pb::TRANSFORM_LOG);
  c.set_bound_penalty(1e4);  // transform: a penalty would do nothing
  ExpectFieldError(c, "search.bound_penalty");
  c = Box(pb::TRANSFORM_LOG);
  c.set_bound_handling(static_cast<pb::BoundHandling>(7));
  ExpectFieldError(c, "search.bound_handling");
  ExpectFieldError(pb::SearchSpace{}, "search.lower");
  c = Box(pb::TRANSFORM_LOG);
  c.add_step_scale(0.5);  // one entry for two coordinates
  ExpectFieldError(c, "search.step_scale");
  c.add_step_scale(0.0);
  ExpectFieldError(c, "search.step_scale[1]");
  c.set_step_scale(1, 11.0);
  ExpectFieldError(c, "search.step_scale[1]");
}

TEST(SearchSpaceTest, StepScaleShrinksACoordinatesSteps) {
  for (auto handling : {pb::BOUND_TRANSFORM, pb::BOUND_REFLECT}) {
    pb::SearchSpace c = Box(pb::TRANSFORM_LOG);
    c.set_bound_handling(handling);
    c.add_step_scale(1.0);
    c.add_step_scale(0.25);
    SearchSpace s(c);
    const Eigen::VectorXd x = s.FromBox(s.ToSearch(s.initial()));
    EXPECT_NEAR(x[0], std::log(10.0), 1e-15);
    EXPECT_NEAR(x[1], std::log(100.0) / 0.25, 1e-13);
    const Eigen::VectorXd k = s.ToNatural(x);
    EXPECT_NEAR(k[0], 10.0, 1e-12);
    EXPECT_NEAR(k[1], 100.0, 1e-11);
    // The same step of 0.1 scales the first gain by e^0.1 and the second by e^0.025.
    const Eigen::VectorXd k2 = s.ToNatural(x.array() + 0.1);
    EXPECT_NEAR(k2[0] / k[0], std::exp(0.1), 1e-12);
    EXPECT_NEAR(k2[1] / k[1], std::exp(0.025), 1e-12);
    // Far outside, both still land in the box.
    const Eigen::VectorXd far = s.ToNatural(x.array() + 40.0);
    EXPECT_LE(far[1], 1000.0);
    EXPECT_GE(far[1], 10.0);
  }
  // All ones is the unscaled space, bit for bit.
  pb::SearchSpace ones = Box(pb::TRANSFORM_LINEAR);
  ones.add_step_scale(1.0);
  ones.add_step_scale(1.0);
  const SearchSpace a(Box(pb::TRANSFORM_LINEAR)), b(ones);
  const Eigen::VectorXd y = Eigen::Vector2d(3.7, 2000.5);
  EXPECT_EQ(a.ToNatural(y), b.ToNatural(y));
  EXPECT_EQ(a.ToSearch(a.initial()), b.ToSearch(b.initial()));
}

}  // namespace
}  // namespace ramone::coordinator

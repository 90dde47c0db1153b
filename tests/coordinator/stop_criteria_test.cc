#include "coordinator/stop_criteria.h"

#include <gtest/gtest.h>

#include "worker/analytic_backend.h"

namespace ramone::coordinator {
namespace {

template <typename F>
std::optional<StopReason> RunUntilStop(Cmaes* es, const StopSettings& s, F f,
                                       int max_gen = 100000) {
  for (int g = 0; g < max_gen; ++g) {
    for (const auto& c : es->Ask()) es->Tell(c.generation, c.index, f(c.x));
    if (auto r = CheckStop(s, *es)) return r;
  }
  return std::nullopt;
}

double SphereOf(const Eigen::VectorXd& x) { return worker::Sphere({x.data(), (size_t)x.size()}); }

TEST(StopCriteriaTest, DefaultsFollowTheTutorial) {
  const StopSettings s = StopSettings::Resolve({}, 4, 0.5);
  EXPECT_EQ(s.max_evaluations, 16000);
  EXPECT_EQ(s.max_generations, 0);
  EXPECT_FALSE(s.target_cost);
  EXPECT_DOUBLE_EQ(s.tol_fun, 1e-12);
  EXPECT_DOUBLE_EQ(s.tol_x, 0.5e-12);
  EXPECT_TRUE(s.stagnation);
  EXPECT_DOUBLE_EQ(s.max_condition, 1e14);
}

TEST(StopCriteriaTest, BadFieldsAreNamed) {
  pb::StopCriteria c;
  c.set_max_evaluations(0);
  try {
    StopSettings::Resolve(c, 3, 1.0);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("stop.max_evaluations"), std::string::npos);
  }
  pb::StopCriteria d;
  d.set_tol_x(-1);
  EXPECT_THROW(StopSettings::Resolve(d, 3, 1.0), std::invalid_argument);
}

TEST(StopCriteriaTest, TargetBudgetAndGenerations) {
  pb::StopCriteria c;
  c.set_target_cost(1e-3);
  Cmaes es(CmaesParams::Make(3), Eigen::VectorXd::Ones(3), 1.0, 1);
  auto r = RunUntilStop(&es, StopSettings::Resolve(c, 3, 1.0), SphereOf);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->name, "target_cost");
  EXPECT_LE(es.best_cost(), 1e-3);

  pb::StopCriteria e;
  e.set_max_evaluations(70);
  Cmaes es2(CmaesParams::Make(3), Eigen::VectorXd::Ones(3), 1.0, 1);
  r = RunUntilStop(&es2, StopSettings::Resolve(e, 3, 1.0), SphereOf);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->name, "max_evaluations");
  EXPECT_EQ(es2.evaluations(), 70);  // lambda = 7 divides 70

  pb::StopCriteria g;
  g.set_max_generations(4);
  Cmaes es3(CmaesParams::Make(3), Eigen::VectorXd::Ones(3), 1.0, 1);
  r = RunUntilStop(&es3, StopSettings::Resolve(g, 3, 1.0), SphereOf);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->name, "max_generations");
  EXPECT_EQ(es3.generation(), 4);
}

TEST(StopCriteriaTest, TolFunOnAFlatFunction) {
  Cmaes es(CmaesParams::Make(3), Eigen::VectorXd::Ones(3), 1.0, 1);
  auto r = RunUntilStop(&es, StopSettings::Resolve({}, 3, 1.0),
                        [](const Eigen::VectorXd&) { return 1.0; });
  ASSERT_TRUE(r);
  EXPECT_EQ(r->name, "tol_fun");
  EXPECT_EQ(es.generation(), 23);  // 10 + ceil(30 * 3 / 7)
}

TEST(StopCriteriaTest, TolXOnSphereWithoutTarget) {
  pb::StopCriteria c;
  c.set_tol_fun(0);  // leave only TolX to fire on the sphere
  c.set_tol_x(1e-6);
  Cmaes es(CmaesParams::Make(3), Eigen::VectorXd::Ones(3), 1.0, 1);
  auto r = RunUntilStop(&es, StopSettings::Resolve(c, 3, 1.0), SphereOf);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->name, "tol_x");
  EXPECT_LT(es.sigma() * es.covariance().diagonal().cwiseSqrt().maxCoeff(), 1e-6);
}

TEST(StopCriteriaTest, ConditionNumber) {
  pb::StopCriteria c;
  c.set_max_condition(1e3);
  Cmaes es(CmaesParams::Make(4), Eigen::VectorXd::Ones(4), 1.0, 1);
  auto r = RunUntilStop(&es, StopSettings::Resolve(c, 4, 1.0), [](const Eigen::VectorXd& x) {
    return worker::Ellipsoid({x.data(), (size_t)x.size()});
  });
  ASSERT_TRUE(r);
  EXPECT_EQ(r->name, "max_condition");
}

TEST(StopCriteriaTest, StagnationOnNoise) {
  // Pure noise: neither best nor median improves, while the range stays wide.
  pb::StopCriteria c;
  control::Rng noise(5);
  Cmaes es(CmaesParams::Make(2), Eigen::VectorXd::Zero(2), 1.0, 1);
  auto r = RunUntilStop(&es, StopSettings::Resolve(c, 2, 1.0),
                        [&](const Eigen::VectorXd&) { return noise.Uniform(); });
  ASSERT_TRUE(r);
  EXPECT_EQ(r->name, "stagnation");
  EXPECT_GE(es.generation(), 120);
}

}  // namespace
}  // namespace ramone::coordinator

#include "coordinator/cmaes.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "worker/analytic_backend.h"

namespace ramone::coordinator {
namespace {

TEST(CmaesParamsTest, TutorialValuesFor4D) {
  const CmaesParams p = CmaesParams::Make(4);
  EXPECT_EQ(p.lambda, 8);
  EXPECT_EQ(p.mu, 4);
  EXPECT_NEAR(p.weights[0], 0.529930, 1e-6);
  EXPECT_NEAR(p.mu_eff, 2.600179, 1e-6);
  EXPECT_NEAR(p.c_sigma, 0.396561, 1e-6);
  EXPECT_NEAR(p.d_sigma, 1.396561, 1e-6);
  EXPECT_NEAR(p.c_c, 0.5, 1e-6);
  EXPECT_NEAR(p.c_1, 0.065167, 1e-6);
  EXPECT_NEAR(p.c_mu, 0.051024, 1e-6);
  EXPECT_NEAR(p.chi_n, 1.880952, 1e-6);
  EXPECT_NEAR(p.weights.head(4).sum(), 1.0, 1e-15);
  EXPECT_EQ(p.weights.tail(4).cwiseAbs().sum(), 0.0);
}

TEST(CmaesParamsTest, TutorialValuesFor10D) {
  const CmaesParams p = CmaesParams::Make(10);
  EXPECT_EQ(p.lambda, 10);
  EXPECT_EQ(p.mu, 5);
  EXPECT_NEAR(p.weights[0], 0.456273, 1e-6);
  EXPECT_NEAR(p.mu_eff, 3.167299, 1e-6);
  EXPECT_NEAR(p.c_sigma, 0.284429, 1e-6);
  EXPECT_NEAR(p.d_sigma, 1.284429, 1e-6);
  EXPECT_NEAR(p.c_c, 0.294990, 1e-6);
  EXPECT_NEAR(p.c_1, 0.015284, 1e-6);
  EXPECT_NEAR(p.c_mu, 0.020154, 1e-6);
}

TEST(CmaesParamsTest, ActiveWeightsAreNegativeAndBounded) {
  const CmaesParams p = CmaesParams::Make(10, 0, 0, true);
  for (int i = p.mu; i < p.lambda; ++i) EXPECT_LT(p.weights[i], 0.0);
  // The weakest of the tutorial's three bounds limits the negative sum.
  const double neg = -p.weights.tail(p.lambda - p.mu).sum();
  const double posdef = (1 - p.c_1 - p.c_mu) / (p.dim * p.c_mu);
  EXPECT_LE(neg, std::min(1 + p.c_1 / p.c_mu, posdef) + 1e-12);
  EXPECT_NEAR(p.weights.head(p.mu).sum(), 1.0, 1e-15);
}

// Weights for a custom mu, computed here from the tutorial's formulas independently of Make:
// positive w'_i = ln(mu + 1/2) - ln i (mu != floor(lambda / 2)), normalised to sum 1.
void ExpectCustomMuWeights(int mu, bool active) {
  const int n = 4, lambda = 8;
  const CmaesParams p = CmaesParams::Make(n, lambda, mu, active);
  SCOPED_TRACE("mu " + std::to_string(mu) + (active ? " active" : ""));
  ASSERT_EQ(p.mu, mu);
  const double pivot = mu == lambda / 2 ? (lambda + 1) / 2.0 : mu + 0.5;
  double sum = 0, sq = 0;
  for (int i = 1; i <= mu; ++i) {
    sum += std::log(pivot) - std::log(i);
    sq += std::pow(std::log(pivot) - std::log(i), 2);
  }
  EXPECT_NEAR(p.mu_eff, sum * sum / sq, 1e-12);
  EXPECT_GE(p.mu_eff, 1.0 - 1e-12);
  EXPECT_LE(p.mu_eff, mu + 1e-12);
  for (int i = 0; i < mu; ++i) {
    EXPECT_NEAR(p.weights[i], (std::log(pivot) - std::log(i + 1.0)) / sum, 1e-12);
    EXPECT_GT(p.weights[i], 0.0);
    if (i > 0) {
      EXPECT_LT(p.weights[i], p.weights[i - 1]);
    }
  }
  EXPECT_NEAR(p.weights.head(mu).sum(), 1.0, 1e-12);
  for (int i = mu; i < lambda; ++i) {
    if (!active) {
      EXPECT_EQ(p.weights[i], 0.0);
      continue;
    }
    EXPECT_LT(p.weights[i], 0.0) << i;  // every weight past mu is negative
    if (i > mu) {
      EXPECT_LT(p.weights[i], p.weights[i - 1]);  // worse ranks weigh more
    }
  }
  if (active && mu < lambda) {
    // Their sum is the smallest of the three bounds (eq. 53).
    double nsum = 0, nsq = 0;
    for (int i = mu + 1; i <= lambda; ++i) {
      nsum += std::log(pivot) - std::log(i);
      nsq += std::pow(std::log(pivot) - std::log(i), 2);
    }
    double bound = 1 + 2 * (nsum * nsum / nsq) / (p.mu_eff + 2);
    if (p.c_mu > 0) {
      bound = std::min({bound, 1 + p.c_1 / p.c_mu, (1 - p.c_1 - p.c_mu) / (n * p.c_mu)});
    }
    EXPECT_NEAR(-p.weights.tail(lambda - mu).sum(), bound, 1e-12);
  }
}

TEST(CmaesParamsTest, WeightsForAnyMu) {
  for (int mu : {1, 2, 6, 8}) {
    for (bool active : {false, true}) ExpectCustomMuWeights(mu, active);
  }
}

TEST(CmaesParamsTest, IssueCasesMu6AndActiveMu2) {
  // The reported failures: mu 6 gave negative positive-weights and mu_eff 1.87; active mu 2
  // gave positive "negative" weights.
  const CmaesParams six = CmaesParams::Make(4, 8, 6);
  EXPECT_GT(six.weights.head(6).minCoeff(), 0.0);
  EXPECT_NEAR(six.mu_eff, 3.7292, 1e-3);
  const CmaesParams two = CmaesParams::Make(4, 8, 2, true);
  EXPECT_LT(two.weights.tail(6).maxCoeff(), 0.0);
  // mu = lambda: plain weighted recombination of all, no negative weight even when active.
  const CmaesParams all = CmaesParams::Make(4, 8, 8, true);
  EXPECT_GT(all.weights.minCoeff(), 0.0);
}

TEST(CmaesTest, CustomMuConvergesOnSphere) {
  for (int mu : {1, 2, 6, 8}) {
    for (bool active : {false, true}) {
      Cmaes es(CmaesParams::Make(4, 8, mu, active), Eigen::VectorXd::Ones(4), 1.0, 5);
      long evals = 0;
      while (evals < 20000 && es.best_cost() > 1e-10) {
        for (const auto& c : es.Ask()) {
          es.Tell(c.generation, c.index, worker::Sphere({c.x.data(), (size_t)c.x.size()}));
        }
        evals = es.evaluations();
      }
      EXPECT_LE(es.best_cost(), 1e-10) << "mu " << mu << " active " << active;
      EXPECT_TRUE(std::isfinite(es.sigma()));
    }
  }
}

TEST(CmaesParamsTest, RejectsBadSettings) {
  EXPECT_THROW(CmaesParams::Make(0), std::invalid_argument);
  EXPECT_THROW(CmaesParams::Make(3, 1), std::invalid_argument);
  EXPECT_THROW(CmaesParams::Make(3, 6, 7), std::invalid_argument);
}

// Runs until f <= 1e-10 or the budget; returns the evaluations used.
long RunSphere(Cmaes* es, long budget) {
  while (es->evaluations() < budget && es->best_cost() > 1e-10) {
    for (const auto& c : es->Ask()) {
      es->Tell(c.generation, c.index, worker::Sphere({c.x.data(), (size_t)c.x.size()}));
    }
  }
  return es->evaluations();
}

TEST(CmaesTest, ConvergesOnSphere) {
  for (bool active : {false, true}) {
    Cmaes es(CmaesParams::Make(10, 0, 0, active), Eigen::VectorXd::Ones(10), 1.0, 11);
    const long evals = RunSphere(&es, 20000);
    EXPECT_LE(es.best_cost(), 1e-10);
    // About 1,650 here and 1,610 in pycma 4.4 (docs/benchmarks.md); far more means a broken update.
    EXPECT_LT(evals, 3000);
    EXPECT_GT(evals, 1000);
  }
}

TEST(CmaesTest, LearnsEllipsoidScaling) {
  Cmaes es(CmaesParams::Make(4), Eigen::VectorXd::Ones(4), 1.0, 5);
  while (es.evaluations() < 20000 && es.best_cost() > 1e-10) {
    for (const auto& c : es.Ask()) {
      es.Tell(c.generation, c.index, worker::Ellipsoid({c.x.data(), (size_t)c.x.size()}));
    }
  }
  ASSERT_LE(es.best_cost(), 1e-10);
  // C's eigenvalue spread tracks the inverse Hessian: weights 1 ... 1e6, so cond ~ 1e6.
  const double cond =
      std::pow(es.eigenvalues_sqrt().maxCoeff() / es.eigenvalues_sqrt().minCoeff(), 2);
  EXPECT_GT(cond, 1e5);
  EXPECT_LT(cond, 1e7);
}

TEST(CmaesTest, TellOrderDoesNotMatter) {
  Cmaes a(CmaesParams::Make(5), Eigen::VectorXd::Constant(5, 2.0), 0.5, 99);
  Cmaes b(CmaesParams::Make(5), Eigen::VectorXd::Constant(5, 2.0), 0.5, 99);
  std::mt19937 shuffle_rng(1);
  for (int g = 0; g < 30; ++g) {
    auto ca = a.Ask();
    auto cb = b.Ask();
    ASSERT_EQ(ca.size(), cb.size());
    for (const auto& c : ca) a.Tell(c.generation, c.index, worker::Rosenbrock({c.x.data(), 5}));
    std::shuffle(cb.begin(), cb.end(), shuffle_rng);
    for (const auto& c : cb) b.Tell(c.generation, c.index, worker::Rosenbrock({c.x.data(), 5}));
  }
  EXPECT_EQ(a.mean(), b.mean());
  EXPECT_EQ(a.sigma(), b.sigma());
  EXPECT_EQ(a.covariance(), b.covariance());
}

TEST(CmaesTest, CheckpointResumesBitIdentically) {
  for (bool active : {false, true}) {
    Cmaes full(CmaesParams::Make(6, 0, 0, active), Eigen::VectorXd::Constant(6, 0.5), 0.3, 4);
    Cmaes* resumed = nullptr;
    std::unique_ptr<Cmaes> holder;
    for (int g = 0; g < 60; ++g) {
      if (g == 23) {
        // Serialise through bytes, as a checkpoint file does.
        std::string bytes;
        ASSERT_TRUE(full.State().SerializeToString(&bytes));
        pb::CmaesState state;
        ASSERT_TRUE(state.ParseFromString(bytes));
        holder = std::make_unique<Cmaes>(state);
        resumed = holder.get();
      }
      const auto cf = full.Ask();
      for (const auto& c : cf)
        full.Tell(c.generation, c.index, worker::Rosenbrock({c.x.data(), 6}));
      if (resumed) {
        const auto cr = resumed->Ask();
        for (std::size_t k = 0; k < cf.size(); ++k) ASSERT_EQ(cf[k].x, cr[k].x);
        for (const auto& c : cr) {
          resumed->Tell(c.generation, c.index, worker::Rosenbrock({c.x.data(), 6}));
        }
      }
    }
    ASSERT_NE(resumed, nullptr);
    EXPECT_EQ(full.State().SerializeAsString(), resumed->State().SerializeAsString());
  }
}

TEST(CmaesTest, AskTellMisuseThrows) {
  Cmaes es(CmaesParams::Make(3), Eigen::VectorXd::Zero(3), 1.0, 1);
  EXPECT_THROW(es.Tell(0, 0, 1.0), std::invalid_argument);  // nothing asked
  const auto c = es.Ask();
  EXPECT_THROW(es.Ask(), std::logic_error);
  EXPECT_THROW(es.State(), std::logic_error);
  EXPECT_THROW(es.Tell(1, 0, 1.0), std::invalid_argument);
  EXPECT_THROW(es.Tell(0, es.params().lambda, 1.0), std::invalid_argument);
  es.Tell(0, 0, 1.0);
  EXPECT_THROW(es.Tell(0, 0, 1.0), std::invalid_argument);
  EXPECT_THROW(Cmaes(CmaesParams::Make(3), Eigen::VectorXd::Zero(2), 1.0, 1),
               std::invalid_argument);
  EXPECT_THROW(Cmaes(CmaesParams::Make(3), Eigen::VectorXd::Zero(3), 0.0, 1),
               std::invalid_argument);
}

TEST(CmaesTest, InfiniteAndNanCostsRankLast) {
  Cmaes es(CmaesParams::Make(2), Eigen::VectorXd::Zero(2), 1.0, 2);
  const auto c = es.Ask();
  for (const auto& k : c) {
    es.Tell(k.generation, k.index, k.index == 0 ? 5.0 : (k.index % 2 ? std::nan("") : HUGE_VAL));
  }
  EXPECT_EQ(es.best_cost(), 5.0);
  EXPECT_EQ(es.best_x(), c[0].x);
  EXPECT_TRUE(es.mean().allFinite());
}

}  // namespace
}  // namespace ramone::coordinator

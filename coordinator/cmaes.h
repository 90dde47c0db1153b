#pragma once

#include <Eigen/Dense>
#include <cstdint>
#include <vector>

#include "control/rng.h"
#include "proto/checkpoint.pb.h"

namespace ramone::coordinator {

// Strategy parameters of CMA-ES, from Hansen's tutorial ("The CMA Evolution
// Strategy: A Tutorial", arXiv:1604.00772, Table 1), for dimension n:
//   lambda = 4 + floor(3 ln n), mu = floor(lambda / 2) unless given, any mu in [1, lambda]
//   w'_i = ln(pivot) - ln i,  i = 1..lambda, pivot = (lambda + 1) / 2 for mu = floor(lambda / 2)
//          (the tutorial's eq. 49), else mu + 1/2 (so exactly w'_1..w'_mu are > 0)
//   mu_eff = (sum_{i<=mu} w'_i)^2 / sum_{i<=mu} w'_i^2
//   c_sigma = (mu_eff + 2) / (n + mu_eff + 5)
//   d_sigma = 1 + 2 max(0, sqrt((mu_eff - 1) / (n + 1)) - 1) + c_sigma
//   c_c = (4 + mu_eff / n) / (n + 4 + 2 mu_eff / n)
//   c_1 = 2 / ((n + 1.3)^2 + mu_eff)
//   c_mu = min(1 - c_1, 2 (mu_eff - 2 + 1/mu_eff) / ((n + 2)^2 + mu_eff))
//   E|N(0, I)| ~ sqrt(n) (1 - 1/(4n) + 1/(21 n^2))
// Positive weights w_1..w_mu = w'_i / sum_{j<=mu} w'_j (they sum to 1). With
// active = true the weights of the w'_i < 0 (i > mu) are negative, scaled as the tutorial's
// eq. (53): w_i = min(1 + c_1/c_mu, 1 + 2 mu_eff^- / (mu_eff + 2),
// (1 - c_1 - c_mu) / (n c_mu)) w'_i / sum_{w'_j<0} |w'_j| (a bound with c_mu = 0 is +inf);
// otherwise they are 0. mu = lambda has no negative weights.
struct CmaesParams {
  int dim = 0;
  int lambda = 0;
  int mu = 0;
  bool active = false;
  Eigen::VectorXd weights;  // size lambda, sorted best first
  double mu_eff = 0, c_sigma = 0, d_sigma = 0, c_c = 0, c_1 = 0, c_mu = 0, chi_n = 0;

  // lambda <= 0 or mu <= 0 take the defaults. Throws std::invalid_argument for
  // dim < 1, lambda < 2 or mu outside [1, lambda].
  static CmaesParams Make(int dim, int lambda = 0, int mu = 0, bool active = false);
};

// One point to evaluate, in search coordinates.
struct Candidate {
  std::int64_t generation = 0;
  int index = 0;
  Eigen::VectorXd x;
};

// CMA-ES with weighted recombination, cumulative step-size adaptation and the
// rank-one plus rank-mu covariance update, exactly as the tutorial's Fig. 7
// (c_m = 1). The eigendecomposition C = B D^2 B^T is refreshed lazily, when
// more than lambda / ((c_1 + c_mu) n 10) evaluations passed since the last one.
// With active weights, the negative ones act in the rank-mu term on
// y_i scaled by n / |C^(-1/2) y_i|^2 (tutorial eq. 46).
//
// Ask/tell as data: Ask() samples the generation's lambda candidates
// x_k = m + sigma B D z_k, z_k ~ N(0, I) from the one Rng. Tell() takes each
// cost by (generation, index) in any order; when all lambda are in, the update
// is applied with the candidates ranked by cost (ties by index, NaN as +inf),
// so arrival order never matters. Costs are minimised.
//
// Throws std::logic_error on Ask() while a generation is pending, and
// std::invalid_argument on a Tell() for another generation, an index out of
// range or a repeated index.
class Cmaes {
 public:
  Cmaes(const CmaesParams& params, const Eigen::VectorXd& mean, double sigma, std::uint64_t seed);
  // Restores a checkpointed state; throws std::invalid_argument if it is inconsistent.
  explicit Cmaes(const pb::CmaesState& state);

  std::vector<Candidate> Ask();
  void Tell(std::int64_t generation, int index, double cost);
  bool pending() const { return pending_; }

  // The complete state between generations (throws std::logic_error when pending).
  pb::CmaesState State() const;

  const CmaesParams& params() const { return params_; }
  const Eigen::VectorXd& mean() const { return mean_; }
  double sigma() const { return sigma_; }
  double sigma0() const { return sigma0_; }
  const Eigen::MatrixXd& covariance() const { return c_; }
  const Eigen::VectorXd& eigenvalues_sqrt() const { return d_; }
  const Eigen::VectorXd& p_sigma() const { return p_sigma_; }
  const Eigen::VectorXd& p_c() const { return p_c_; }
  std::int64_t generation() const { return generation_; }
  std::int64_t evaluations() const { return evaluations_; }
  const Eigen::VectorXd& best_x() const { return best_x_; }
  double best_cost() const { return best_cost_; }
  const std::vector<double>& best_history() const { return best_history_; }
  const std::vector<double>& median_history() const { return median_history_; }
  const std::vector<double>& last_costs() const { return last_costs_; }

 private:
  void Update();
  void Decompose();

  CmaesParams params_;
  control::Rng rng_;
  Eigen::VectorXd mean_;
  double sigma_ = 0, sigma0_ = 0;
  Eigen::MatrixXd c_, b_;
  Eigen::VectorXd d_, p_sigma_, p_c_;
  std::int64_t generation_ = 0, evaluations_ = 0, eigen_evaluations_ = 0;
  Eigen::VectorXd best_x_;
  double best_cost_;
  std::int64_t best_generation_ = -1;
  std::vector<double> best_history_, median_history_, last_costs_;
  // The generation in flight.
  bool pending_ = false;
  std::vector<Eigen::VectorXd> xs_;
  std::vector<double> costs_;
  std::vector<bool> told_;
  int told_count_ = 0;
};

}  // namespace ramone::coordinator

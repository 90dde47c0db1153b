#include "coordinator/cmaes.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>

#include "coordinator/median.h"

namespace ramone::coordinator {
namespace {

std::vector<double> ToVector(const Eigen::VectorXd& v) { return {v.data(), v.data() + v.size()}; }

template <typename Repeated>
Eigen::VectorXd FromRepeated(const Repeated& r) {
  Eigen::VectorXd v(r.size());
  for (int i = 0; i < r.size(); ++i) v[i] = r[i];
  return v;
}

template <typename Repeated>
Eigen::MatrixXd MatrixFromRepeated(const Repeated& r, int n) {
  Eigen::MatrixXd m(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) m(i, j) = r[i * n + j];
  return m;
}

}  // namespace

CmaesParams CmaesParams::Make(int dim, int lambda, int mu, bool active) {
  if (dim < 1) throw std::invalid_argument("cmaes: dimension must be >= 1");
  const double n = dim;
  CmaesParams p;
  p.dim = dim;
  p.lambda = lambda > 0 ? lambda : 4 + static_cast<int>(std::floor(3.0 * std::log(n)));
  if (p.lambda < 2) throw std::invalid_argument("cmaes.lambda must be >= 2");
  p.mu = mu > 0 ? mu : p.lambda / 2;
  if (p.mu < 1 || p.mu > p.lambda) throw std::invalid_argument("cmaes.mu must be in [1, lambda]");
  p.active = active;

  // Raw weights w'_i = ln(pivot) - ln i, i = 1..lambda: the tutorial's pivot (lambda + 1) / 2 for
  // the default mu = floor(lambda / 2), else mu + 1/2, so that exactly w'_1..w'_mu are positive
  // and w'_(mu+1)..w'_lambda are <= 0 for any mu in [1, lambda].
  const double pivot = p.mu == p.lambda / 2 ? (p.lambda + 1) / 2.0 : p.mu + 0.5;
  Eigen::VectorXd raw(p.lambda);
  for (int i = 0; i < p.lambda; ++i) raw[i] = std::log(pivot) - std::log(i + 1.0);
  const Eigen::VectorXd pos = raw.head(p.mu);
  p.mu_eff = pos.sum() * pos.sum() / pos.squaredNorm();

  p.c_sigma = (p.mu_eff + 2.0) / (n + p.mu_eff + 5.0);
  p.d_sigma = 1.0 + 2.0 * std::max(0.0, std::sqrt((p.mu_eff - 1.0) / (n + 1.0)) - 1.0) + p.c_sigma;
  p.c_c = (4.0 + p.mu_eff / n) / (n + 4.0 + 2.0 * p.mu_eff / n);
  p.c_1 = 2.0 / ((n + 1.3) * (n + 1.3) + p.mu_eff);
  p.c_mu = std::min(1.0 - p.c_1,
                    2.0 * (p.mu_eff - 2.0 + 1.0 / p.mu_eff) / ((n + 2.0) * (n + 2.0) + p.mu_eff));
  p.chi_n = std::sqrt(n) * (1.0 - 1.0 / (4.0 * n) + 1.0 / (21.0 * n * n));

  p.weights = Eigen::VectorXd::Zero(p.lambda);
  p.weights.head(p.mu) = pos / pos.sum();
  // Negative weights (active CMA): the raw weights below zero, scaled so that they respect the
  // tutorial's three bounds (eq. 53). A zero raw weight (odd lambda, default mu) stays zero.
  // With c_mu = 0 (mu_eff = 1) the first and third bound are infinite and the second decides.
  double neg_sum = 0.0, neg_sq = 0.0;
  for (int i = p.mu; i < p.lambda; ++i) {
    if (raw[i] < 0) {
      neg_sum += raw[i];
      neg_sq += raw[i] * raw[i];
    }
  }
  if (active && neg_sum < 0) {
    const double mu_eff_neg = neg_sum * neg_sum / neg_sq;
    const double inf = std::numeric_limits<double>::infinity();
    const double alpha_mu = p.c_mu > 0 ? 1.0 + p.c_1 / p.c_mu : inf;
    const double alpha_mueff = 1.0 + 2.0 * mu_eff_neg / (p.mu_eff + 2.0);
    const double alpha_posdef = p.c_mu > 0 ? (1.0 - p.c_1 - p.c_mu) / (n * p.c_mu) : inf;
    const double scale = std::min({alpha_mu, alpha_mueff, alpha_posdef});
    for (int i = p.mu; i < p.lambda; ++i) {
      if (raw[i] < 0) p.weights[i] = scale * raw[i] / -neg_sum;
    }
  }
  return p;
}

Cmaes::Cmaes(const CmaesParams& params, const Eigen::VectorXd& mean, double sigma,
             std::uint64_t seed)
    : params_(params),
      rng_(seed),
      mean_(mean),
      sigma_(sigma),
      sigma0_(sigma),
      best_cost_(std::numeric_limits<double>::infinity()) {
  const int n = params_.dim;
  if (mean.size() != n) throw std::invalid_argument("cmaes: mean has the wrong dimension");
  if (!(sigma > 0) || !std::isfinite(sigma))
    throw std::invalid_argument("cmaes.sigma0 must be > 0");
  if (!mean.allFinite()) throw std::invalid_argument("cmaes: initial mean is not finite");
  c_ = Eigen::MatrixXd::Identity(n, n);
  b_ = Eigen::MatrixXd::Identity(n, n);
  d_ = Eigen::VectorXd::Ones(n);
  p_sigma_ = Eigen::VectorXd::Zero(n);
  p_c_ = Eigen::VectorXd::Zero(n);
  best_x_ = mean_;
}

Cmaes::Cmaes(const pb::CmaesState& s)
    : params_(CmaesParams::Make(s.dim(), s.lambda(), s.mu(), s.active())),
      rng_(control::Rng::State{}),
      best_cost_(s.best_cost()) {
  const int n = s.dim();
  if (s.mean_size() != n || s.c_size() != n * n || s.b_size() != n * n || s.d_size() != n ||
      s.p_sigma_size() != n || s.p_c_size() != n || s.best_x_size() != n || s.rng().s_size() != 4) {
    throw std::invalid_argument("cmaes checkpoint: field sizes do not match dim");
  }
  control::Rng::State rs;
  for (int i = 0; i < 4; ++i) rs.s[i] = s.rng().s(i);
  rs.has_spare = s.rng().has_spare();
  rs.spare = s.rng().spare();
  rng_ = control::Rng(rs);
  mean_ = FromRepeated(s.mean());
  sigma_ = s.sigma();
  sigma0_ = s.sigma0();
  c_ = MatrixFromRepeated(s.c(), n);
  b_ = MatrixFromRepeated(s.b(), n);
  d_ = FromRepeated(s.d());
  p_sigma_ = FromRepeated(s.p_sigma());
  p_c_ = FromRepeated(s.p_c());
  generation_ = s.generation();
  evaluations_ = s.evaluations();
  eigen_evaluations_ = s.eigen_evaluations();
  best_x_ = FromRepeated(s.best_x());
  best_generation_ = s.best_generation();
  best_history_.assign(s.best_history().begin(), s.best_history().end());
  median_history_.assign(s.median_history().begin(), s.median_history().end());
  last_costs_.assign(s.last_costs().begin(), s.last_costs().end());
}

pb::CmaesState Cmaes::State() const {
  if (pending_) throw std::logic_error("cmaes: State() while a generation is pending");
  const int n = params_.dim;
  pb::CmaesState s;
  s.set_dim(n);
  s.set_lambda(params_.lambda);
  s.set_mu(params_.mu);
  s.set_active(params_.active);
  for (double v : ToVector(mean_)) s.add_mean(v);
  s.set_sigma(sigma_);
  s.set_sigma0(sigma0_);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      s.add_c(c_(i, j));
      s.add_b(b_(i, j));
    }
  }
  for (double v : ToVector(d_)) s.add_d(v);
  for (double v : ToVector(p_sigma_)) s.add_p_sigma(v);
  for (double v : ToVector(p_c_)) s.add_p_c(v);
  s.set_generation(generation_);
  s.set_evaluations(evaluations_);
  s.set_eigen_evaluations(eigen_evaluations_);
  for (double v : ToVector(best_x_)) s.add_best_x(v);
  s.set_best_cost(best_cost_);
  s.set_best_generation(best_generation_);
  const control::Rng::State& rs = rng_.state();
  for (auto w : rs.s) s.mutable_rng()->add_s(w);
  s.mutable_rng()->set_has_spare(rs.has_spare);
  s.mutable_rng()->set_spare(rs.spare);
  for (double v : best_history_) s.add_best_history(v);
  for (double v : median_history_) s.add_median_history(v);
  for (double v : last_costs_) s.add_last_costs(v);
  return s;
}

std::vector<Candidate> Cmaes::Ask() {
  if (pending_) throw std::logic_error("cmaes: Ask() while generation is still pending");
  const int n = params_.dim;
  std::vector<Candidate> out;
  xs_.assign(params_.lambda, Eigen::VectorXd());
  for (int k = 0; k < params_.lambda; ++k) {
    Eigen::VectorXd z(n);
    for (int i = 0; i < n; ++i) z[i] = rng_.Normal();
    xs_[k] = mean_ + sigma_ * (b_ * d_.cwiseProduct(z));
    out.push_back({generation_, k, xs_[k]});
  }
  costs_.assign(params_.lambda, 0.0);
  told_.assign(params_.lambda, false);
  told_count_ = 0;
  pending_ = true;
  return out;
}

void Cmaes::Tell(std::int64_t generation, int index, double cost) {
  if (!pending_ || generation != generation_) {
    throw std::invalid_argument("cmaes: Tell() for generation " + std::to_string(generation) +
                                " but generation " + std::to_string(generation_) +
                                (pending_ ? " is pending" : " was not asked"));
  }
  if (index < 0 || index >= params_.lambda) {
    throw std::invalid_argument("cmaes: Tell() index " + std::to_string(index) + " out of range");
  }
  if (told_[index]) {
    throw std::invalid_argument("cmaes: Tell() index " + std::to_string(index) + " told twice");
  }
  told_[index] = true;
  costs_[index] = std::isnan(cost) ? std::numeric_limits<double>::infinity() : cost;
  if (++told_count_ == params_.lambda) Update();
}

void Cmaes::Update() {
  const int n = params_.dim;
  const int lambda = params_.lambda;
  const CmaesParams& p = params_;

  // Rank by cost, ties by index.
  std::vector<int> order(lambda);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return costs_[a] < costs_[b]; });

  evaluations_ += lambda;
  if (costs_[order[0]] < best_cost_) {
    best_cost_ = costs_[order[0]];
    best_x_ = xs_[order[0]];
    best_generation_ = generation_;
  }
  best_history_.push_back(costs_[order[0]]);
  median_history_.push_back(Median(costs_));
  last_costs_ = costs_;

  // y_i = (x_i - m) / sigma in rank order; recombination with the positive weights.
  Eigen::MatrixXd y(n, lambda);
  for (int k = 0; k < lambda; ++k) y.col(k) = (xs_[order[k]] - mean_) / sigma_;
  Eigen::VectorXd y_w = Eigen::VectorXd::Zero(n);
  for (int k = 0; k < p.mu; ++k) y_w += p.weights[k] * y.col(k);
  mean_ += sigma_ * y_w;

  // C^(-1/2) = B D^-1 B^T.
  const Eigen::MatrixXd c_inv_sqrt = b_ * d_.cwiseInverse().asDiagonal() * b_.transpose();

  // Step-size path and cumulative step-size adaptation.
  p_sigma_ = (1.0 - p.c_sigma) * p_sigma_ +
             std::sqrt(p.c_sigma * (2.0 - p.c_sigma) * p.mu_eff) * (c_inv_sqrt * y_w);
  const double ps_norm = p_sigma_.norm();
  const double gen_factor =
      std::sqrt(1.0 - std::pow(1.0 - p.c_sigma, 2.0 * static_cast<double>(generation_ + 1)));
  const bool h_sigma = ps_norm / gen_factor < (1.4 + 2.0 / (n + 1.0)) * p.chi_n;

  // Covariance path (stalled when h_sigma is false).
  p_c_ = (1.0 - p.c_c) * p_c_ + (h_sigma ? std::sqrt(p.c_c * (2.0 - p.c_c) * p.mu_eff) : 0.0) * y_w;
  const double delta_h = (1.0 - (h_sigma ? 1.0 : 0.0)) * p.c_c * (2.0 - p.c_c);

  // Rank-mu term; negative weights act on y_i rescaled to length sqrt(n) in C^(-1/2) metric.
  Eigen::MatrixXd rank_mu = Eigen::MatrixXd::Zero(n, n);
  for (int k = 0; k < lambda; ++k) {
    double w = p.weights[k];
    if (w == 0.0) continue;
    if (w < 0.0) w *= n / (c_inv_sqrt * y.col(k)).squaredNorm();
    rank_mu += w * y.col(k) * y.col(k).transpose();
  }
  c_ = (1.0 + p.c_1 * delta_h - p.c_1 - p.c_mu * p.weights.sum()) * c_ +
       p.c_1 * p_c_ * p_c_.transpose() + p.c_mu * rank_mu;

  sigma_ *= std::exp((p.c_sigma / p.d_sigma) * (ps_norm / p.chi_n - 1.0));

  ++generation_;
  pending_ = false;

  // Lazy eigendecomposition.
  if (static_cast<double>(evaluations_ - eigen_evaluations_) >
      lambda / ((p.c_1 + p.c_mu) * n * 10.0)) {
    Decompose();
  }
}

void Cmaes::Decompose() {
  eigen_evaluations_ = evaluations_;
  // Enforce symmetry, then C = B diag(D^2) B^T.
  c_ = 0.5 * (c_ + c_.transpose()).eval();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(c_);
  Eigen::VectorXd eig = solver.eigenvalues().cwiseMax(1e-300);
  b_ = solver.eigenvectors();
  d_ = eig.cwiseSqrt();
}

}  // namespace ramone::coordinator

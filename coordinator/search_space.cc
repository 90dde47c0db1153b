#include "coordinator/search_space.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "spdlog/fmt/fmt.h"

namespace ramone::coordinator {

SearchSpace::SearchSpace(const pb::SearchSpace& c) {
  const int n = c.lower_size();
  if (n < 1) throw std::invalid_argument("search.lower is empty");
  if (c.upper_size() != n)
    throw std::invalid_argument("search.upper must have as many entries as search.lower");
  if (c.initial_size() != n)
    throw std::invalid_argument("search.initial must have as many entries as search.lower");
  log_ = c.transform() != pb::TRANSFORM_LINEAR;
  lower_.resize(n);
  upper_.resize(n);
  initial_.resize(n);
  for (int i = 0; i < n; ++i) {
    const std::string at = fmt::format("[{}]", i);
    lower_[i] = c.lower(i);
    upper_[i] = c.upper(i);
    initial_[i] = c.initial(i);
    if (!std::isfinite(lower_[i]))
      throw std::invalid_argument("search.lower" + at + " is not finite");
    if (!std::isfinite(upper_[i]))
      throw std::invalid_argument("search.upper" + at + " is not finite");
    if (!(lower_[i] < upper_[i]))
      throw std::invalid_argument("search.upper" + at + " must exceed search.lower" + at);
    if (log_ && !(lower_[i] > 0)) {
      throw std::invalid_argument("search.lower" + at + " must be > 0 for the log transform");
    }
    if (!(initial_[i] >= lower_[i] && initial_[i] <= upper_[i])) {
      throw std::invalid_argument("search.initial" + at + " is outside [lower, upper]");
    }
  }
  reflect_ = c.bound_handling() != pb::BOUND_PENALTY;
  if (!pb::BoundHandling_IsValid(c.bound_handling())) {
    throw std::invalid_argument("search.bound_handling is not a known bound handling");
  }
  if (reflect_) {
    if (c.has_bound_penalty()) {
      throw std::invalid_argument(
          "search.bound_penalty is only used with bound_handling: BOUND_PENALTY (the default "
          "BOUND_REFLECT adds nothing to the cost); remove it or choose BOUND_PENALTY");
    }
  } else {
    if (!c.has_bound_penalty()) {
      throw std::invalid_argument("search.bound_penalty is required with BOUND_PENALTY");
    }
    penalty_ = c.bound_penalty();
    if (!(penalty_ > 0) || !(penalty_ <= 1e12)) {
      throw std::invalid_argument(
          "search.bound_penalty must be in (0, 1e12]: without a penalty the mean drifts out of "
          "the box unopposed");
    }
  }
  lo_x_ = ToSearch(lower_);
  hi_x_ = ToSearch(upper_);
}

Eigen::VectorXd SearchSpace::ToSearch(const Eigen::VectorXd& natural) const {
  return log_ ? Eigen::VectorXd(natural.array().log()) : natural;
}

Eigen::VectorXd SearchSpace::Clip(const Eigen::VectorXd& x) const {
  return x.cwiseMax(lo_x_).cwiseMin(hi_x_);
}

Eigen::VectorXd SearchSpace::IntoBox(const Eigen::VectorXd& x) const {
  if (!reflect_) return Clip(x);
  Eigen::VectorXd y(x.size());
  for (int i = 0; i < x.size(); ++i) {
    const double lo = lo_x_[i], w = hi_x_[i] - lo_x_[i];
    if (!std::isfinite(x[i])) {
      y[i] = x[i];  // NaN stays NaN: the evaluation reports it
      continue;
    }
    if (x[i] >= lo && x[i] <= hi_x_[i]) {
      y[i] = x[i];  // inside: the identity, exactly
      continue;
    }
    double t = std::fmod(x[i] - lo, 2.0 * w);
    if (t < 0) t += 2.0 * w;
    y[i] = t <= w ? lo + t : lo + 2.0 * w - t;
    y[i] = std::min(std::max(y[i], lo), hi_x_[i]);
  }
  return y;
}

Eigen::VectorXd SearchSpace::ToNatural(const Eigen::VectorXd& x) const {
  const Eigen::VectorXd inside = IntoBox(x);
  if (!log_) return inside;
  Eigen::VectorXd k = inside.array().exp();
  // exp(ln lo) may round just outside the box; keep the evaluated gains inside.
  return k.cwiseMax(lower_).cwiseMin(upper_);
}

double SearchSpace::Penalty(const Eigen::VectorXd& x) const {
  if (reflect_) return 0.0;
  return penalty_ * (x - Clip(x)).squaredNorm();
}

}  // namespace ramone::coordinator

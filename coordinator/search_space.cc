#include "coordinator/search_space.h"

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
  if (c.has_bound_penalty()) penalty_ = c.bound_penalty();
  if (!(penalty_ >= 0) || !std::isfinite(penalty_)) {
    throw std::invalid_argument("search.bound_penalty must be finite and >= 0");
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

Eigen::VectorXd SearchSpace::ToNatural(const Eigen::VectorXd& x) const {
  const Eigen::VectorXd clipped = Clip(x);
  if (!log_) return clipped;
  Eigen::VectorXd k = clipped.array().exp();
  // exp(ln lo) may round just outside the box; keep the evaluated gains inside.
  return k.cwiseMax(lower_).cwiseMin(upper_);
}

double SearchSpace::Penalty(const Eigen::VectorXd& x) const {
  return penalty_ * (x - Clip(x)).squaredNorm();
}

}  // namespace ramone::coordinator

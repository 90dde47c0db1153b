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
  step_scale_ = Eigen::VectorXd::Ones(n);
  if (c.step_scale_size() != 0 && c.step_scale_size() != n) {
    throw std::invalid_argument(
        "search.step_scale must be empty or have as many entries as search.lower");
  }
  for (int i = 0; i < c.step_scale_size(); ++i) {
    step_scale_[i] = c.step_scale(i);
    if (!(step_scale_[i] > 0 && step_scale_[i] <= 10)) {
      throw std::invalid_argument(fmt::format("search.step_scale[{}] must be in (0, 10]", i));
    }
  }
  if (!pb::BoundHandling_IsValid(c.bound_handling())) {
    throw std::invalid_argument("search.bound_handling is not a known bound handling");
  }
  handling_ = c.bound_handling() == pb::BOUND_HANDLING_UNSPECIFIED ? pb::BOUND_TRANSFORM
                                                                   : c.bound_handling();
  if (handling_ != pb::BOUND_PENALTY) {
    if (c.has_bound_penalty()) {
      throw std::invalid_argument(
          "search.bound_penalty is only used with bound_handling: BOUND_PENALTY (" +
          pb::BoundHandling_Name(handling_) +
          " adds nothing to the cost); remove it or choose BOUND_PENALTY");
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
  al_.resize(n);
  au_.resize(n);
  for (int i = 0; i < n; ++i) {
    const double w = hi_x_[i] - lo_x_[i];
    al_[i] = std::min(w / 2.0, (1.0 + std::abs(lo_x_[i])) / 20.0);
    au_[i] = std::min(w / 2.0, (1.0 + std::abs(hi_x_[i])) / 20.0);
  }
}

Eigen::VectorXd SearchSpace::ToSearch(const Eigen::VectorXd& natural) const {
  const Eigen::VectorXd t = log_ ? Eigen::VectorXd(natural.array().log()) : natural;
  return t.cwiseQuotient(step_scale_);
}

Eigen::VectorXd SearchSpace::Clip(const Eigen::VectorXd& x) const {
  return x.cwiseMax(lo_x_).cwiseMin(hi_x_);
}

Eigen::VectorXd SearchSpace::IntoBox(const Eigen::VectorXd& x) const {
  if (handling_ == pb::BOUND_PENALTY) return Clip(x);
  Eigen::VectorXd y(x.size());
  for (int i = 0; i < x.size(); ++i) {
    const double lo = lo_x_[i], hi = hi_x_[i], w = hi - lo;
    double v = x[i];
    if (!std::isfinite(v)) {
      y[i] = v;  // NaN stays NaN: the evaluation reports it
      continue;
    }
    if (handling_ == pb::BOUND_REFLECT) {
      if (v < lo || v > hi) {
        double t = std::fmod(v - lo, 2.0 * w);
        if (t < 0) t += 2.0 * w;
        v = t <= w ? lo + t : lo + 2.0 * w - t;
      }
      y[i] = std::min(std::max(v, lo), hi);
      continue;
    }
    // BOUND_TRANSFORM (pycma's BoxConstraintsLinQuadTransformation).
    const double al = al_[i], au = au_[i];
    if (v < lo + al || v > hi - au) {
      const double start = lo - 2.0 * al - w / 2.0;
      if (v < start || v > hi + 2.0 * au + w / 2.0) {
        const double period = 2.0 * (w + al + au);
        v -= period * std::floor((v - start) / period);
      }
      if (v > hi + au) v -= 2.0 * (v - hi - au);
      if (v < lo - al) v += 2.0 * (lo - al - v);
      if (v < lo + al) {
        v = lo + (v - (lo - al)) * (v - (lo - al)) / (4.0 * al);
      } else if (v > hi - au) {
        v = hi - (v - (hi + au)) * (v - (hi + au)) / (4.0 * au);
      }
    }
    y[i] = std::min(std::max(v, lo), hi);
  }
  return y;
}

Eigen::VectorXd SearchSpace::FromBox(const Eigen::VectorXd& y) const {
  if (handling_ != pb::BOUND_TRANSFORM) return y;
  Eigen::VectorXd x = y;
  for (int i = 0; i < y.size(); ++i) {
    const double lo = lo_x_[i], hi = hi_x_[i], al = al_[i], au = au_[i];
    const double v = std::min(std::max(y[i], lo), hi);
    if (v < lo + al) {
      x[i] = lo - al + 2.0 * std::sqrt(al * (v - lo));
    } else if (v > hi - au) {
      x[i] = hi + au - 2.0 * std::sqrt(au * (hi - v));
    } else {
      x[i] = v;
    }
  }
  return x;
}

Eigen::VectorXd SearchSpace::ToNatural(const Eigen::VectorXd& x) const {
  const Eigen::VectorXd inside = IntoBox(x).cwiseProduct(step_scale_);
  // With a step scale the product may round just outside the box (a no-op at scale 1).
  if (!log_) return inside.cwiseMax(lower_).cwiseMin(upper_);
  Eigen::VectorXd k = inside.array().exp();
  // exp(ln lo) may round just outside the box; keep the evaluated gains inside.
  return k.cwiseMax(lower_).cwiseMin(upper_);
}

double SearchSpace::Penalty(const Eigen::VectorXd& x) const {
  if (handling_ != pb::BOUND_PENALTY) return 0.0;
  return penalty_ * (x - Clip(x)).squaredNorm();
}

}  // namespace ramone::coordinator

#pragma once

#include <Eigen/Dense>
#include <vector>

#include "proto/ramone.pb.h"

namespace ramone::coordinator {

// The map between CMA-ES's search coordinates x and natural values K (gains).
//   LOG     x_i = ln K_i,  K_i = exp(clip(x_i, ln lo_i, ln hi_i))   (requires lo_i > 0)
//   LINEAR  x_i = K_i,     K_i = clip(x_i, lo_i, hi_i)
// In log coordinates a step of sigma changes every gain by the same factor e^sigma whatever its
// units, which is why the gains (N m/rad next to rad) are searched that way. A point outside
// the box is evaluated at its projection onto the box, and CMA-ES is told
//   cost + bound_penalty * |x - clip(x)|^2   (search units)
// so that the distribution is pulled back inside without resampling.
class SearchSpace {
 public:
  // Throws std::invalid_argument naming the field: lower/upper/initial sizes must agree (n >= 1),
  // lo < hi, finite, lo > 0 for LOG, initial inside [lo, hi], bound_penalty >= 0.
  explicit SearchSpace(const pb::SearchSpace& config);

  int dim() const { return static_cast<int>(lower_.size()); }
  Eigen::VectorXd ToSearch(const Eigen::VectorXd& natural) const;
  // Natural values of the projection of x onto the box.
  Eigen::VectorXd ToNatural(const Eigen::VectorXd& x) const;
  double Penalty(const Eigen::VectorXd& x) const;
  const Eigen::VectorXd& initial() const { return initial_; }

 private:
  Eigen::VectorXd Clip(const Eigen::VectorXd& x) const;

  bool log_ = true;
  Eigen::VectorXd lower_, upper_, initial_;  // natural units
  Eigen::VectorXd lo_x_, hi_x_;              // search units
  double penalty_ = 1e4;
};

}  // namespace ramone::coordinator

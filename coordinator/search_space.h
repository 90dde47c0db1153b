#pragma once

#include <Eigen/Dense>
#include <vector>

#include "proto/ramone.pb.h"

namespace ramone::coordinator {

// The map between CMA-ES's search coordinates x and natural values K (gains).
//   LOG     x_i = ln K_i,  K_i = exp(b(x)_i)   (requires lo_i > 0)
//   LINEAR  x_i = K_i,     K_i = b(x)_i
// In log coordinates a step of sigma changes every gain by the same factor e^sigma whatever its
// units, which is why the gains (N m/rad next to rad) are searched that way. b maps a point
// into the box [lo, hi] (search units), by search.bound_handling:
//   BOUND_REFLECT (default)  b = the point mirrored into the box, coordinate by coordinate:
//       with w = hi - lo and t = (x - lo) mod 2w, b = lo + t for t <= w, else lo + 2w - t.
//     The identity inside the box, continuous, and periodic outside, so CMA-ES sees the cost
//     of a folded copy of the box and is told the cost alone: an optimum on a bound is an
//     ordinary optimum of the folded landscape, nothing is added to the cost, and the
//     covariance is not bent by a penalty (the issue with a fixed penalty: a weight of 1e4
//     next to costs of order 10 made C ill-conditioned, condition 2.6e4 on a 4-D test).
//   BOUND_PENALTY  b = clip(x) (the box projection), and CMA-ES is told
//       cost + bound_penalty * |x - clip(x)|^2   (search units), bound_penalty > 0 required.
//     The old behaviour, kept for the paper sweep's reproduction and for comparison.
class SearchSpace {
 public:
  // Throws std::invalid_argument naming the field: lower/upper/initial sizes must agree (n >= 1),
  // lo < hi, finite, lo > 0 for LOG, initial inside [lo, hi]; BOUND_PENALTY needs
  // bound_penalty finite and in (0, 1e12]; BOUND_REFLECT refuses a bound_penalty (it would do
  // nothing). An unset bound_handling is BOUND_REFLECT.
  explicit SearchSpace(const pb::SearchSpace& config);

  int dim() const { return static_cast<int>(lower_.size()); }
  Eigen::VectorXd ToSearch(const Eigen::VectorXd& natural) const;
  // Natural values of b(x), the point x maps to in the box.
  Eigen::VectorXd ToNatural(const Eigen::VectorXd& x) const;
  // What is added to the cost CMA-ES is told (0 for BOUND_REFLECT).
  double Penalty(const Eigen::VectorXd& x) const;
  // b(x) in search units.
  Eigen::VectorXd IntoBox(const Eigen::VectorXd& x) const;
  bool reflect() const { return reflect_; }
  const Eigen::VectorXd& initial() const { return initial_; }

 private:
  Eigen::VectorXd Clip(const Eigen::VectorXd& x) const;

  bool log_ = true;
  bool reflect_ = true;
  Eigen::VectorXd lower_, upper_, initial_;  // natural units
  Eigen::VectorXd lo_x_, hi_x_;              // search units
  double penalty_ = 0.0;
};

}  // namespace ramone::coordinator

#pragma once

#include <Eigen/Dense>
#include <vector>

#include "proto/job.pb.h"

namespace ramone::coordinator {

// The map between CMA-ES's search coordinates x and natural values K (gains).
//   LOG     x_i = ln K_i,  K_i = exp(b(x)_i)   (requires lo_i > 0)
//   LINEAR  x_i = K_i,     K_i = b(x)_i
// each divided by search.step_scale[i] (default 1): x_i = ln K_i / s_i, K_i = exp(s_i b(x)_i),
// so a step sigma moves coordinate i by s_i sigma in transform units (an initial covariance
// diag(s^2)); the box and its margins are in these scaled units.
// In log coordinates a step of sigma changes every gain by the same factor e^sigma whatever its
// units, which is why the gains (N m/rad next to rad) are searched that way. b maps a point
// into the box [lo, hi] (search units), coordinate by coordinate, by search.bound_handling:
//   BOUND_TRANSFORM (default)  pycma's BoundTransform (BoxConstraintsLinQuadTransformation,
//     Hansen's cma package): with margins a_l = min(w / 2, (1 + |lo|) / 20) and
//     a_u = min(w / 2, (1 + |hi|) / 20), w = hi - lo, x is first shifted by the period
//     2 (w + a_l + a_u) and mirrored at lo - a_l and hi + a_u into [lo - a_l, hi + a_u], then
//       b = lo + (x - lo + a_l)^2 / (4 a_l)   for x < lo + a_l
//       b = x                                 for lo + a_l <= x <= hi - a_u
//       b = hi - (x - hi - a_u)^2 / (4 a_u)   for x > hi - a_u.
//     The identity inside, continuously differentiable, every point lands in the box, and
//     CMA-ES is told the cost alone: an optimum on a bound becomes a smooth, well-conditioned
//     optimum of cost(b(x)) at x = lo - a_l, so the covariance is not bent by a penalty (a
//     fixed penalty of 1e4 next to costs of order 10 made C ill-conditioned, condition 2.6e4
//     on a 4-D test). The start point is mapped back with the inverse (FromBox).
//   BOUND_REFLECT  b = x mirrored into the box (t = (x - lo) mod 2w, b = lo + t for t <= w,
//     else lo + 2w - t): the identity inside and no penalty, but an optimum on a bound with a
//     nonzero slope becomes a kink; kept for comparison (ramone-cma-bench).
//   BOUND_PENALTY  b = clip(x) (the box projection), and CMA-ES is told
//       cost + bound_penalty * |x - clip(x)|^2   (search units), bound_penalty > 0 required.
//     The old behaviour, kept for the paper sweep's reproduction and for comparison.
class SearchSpace {
 public:
  // Throws std::invalid_argument naming the field: lower/upper/initial sizes must agree (n >= 1),
  // lo < hi, finite, lo > 0 for LOG, initial inside [lo, hi], step_scale empty or n entries in
  // (0, 10]; BOUND_PENALTY needs
  // bound_penalty finite and in (0, 1e12]; the other handlings refuse a bound_penalty (it would
  // do nothing). An unset bound_handling is BOUND_TRANSFORM.
  explicit SearchSpace(const pb::SearchSpace& config);

  int dim() const { return static_cast<int>(lower_.size()); }
  Eigen::VectorXd ToSearch(const Eigen::VectorXd& natural) const;
  // Natural values of b(x), the point x maps to in the box.
  Eigen::VectorXd ToNatural(const Eigen::VectorXd& x) const;
  // What is added to the cost CMA-ES is told (0 unless BOUND_PENALTY).
  double Penalty(const Eigen::VectorXd& x) const;
  // b(x) in search units.
  Eigen::VectorXd IntoBox(const Eigen::VectorXd& x) const;
  // A search point x with b(x) = y for y inside the box (the inverse on the box; the identity
  // for BOUND_PENALTY and BOUND_REFLECT). For a CMA-ES mean that starts at natural values K:
  // FromBox(ToSearch(K)).
  Eigen::VectorXd FromBox(const Eigen::VectorXd& y) const;
  pb::BoundHandling handling() const { return handling_; }
  const Eigen::VectorXd& initial() const { return initial_; }

 private:
  Eigen::VectorXd Clip(const Eigen::VectorXd& x) const;

  bool log_ = true;
  pb::BoundHandling handling_ = pb::BOUND_TRANSFORM;
  Eigen::VectorXd al_, au_;                  // BOUND_TRANSFORM's margins
  Eigen::VectorXd lower_, upper_, initial_;  // natural units
  Eigen::VectorXd lo_x_, hi_x_;              // search units
  Eigen::VectorXd step_scale_;               // search.step_scale, all 1 when empty
  double penalty_ = 0.0;
};

}  // namespace ramone::coordinator

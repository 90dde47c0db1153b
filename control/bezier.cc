#include "control/bezier.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace ramone::control {
namespace {

// de Casteljau on `n` points in place; returns the point at s.
double DeCasteljau(std::array<double, Bezier::kMaxDegree + 1> p, std::size_t n, double s) {
  for (std::size_t level = n; level > 1; --level) {
    for (std::size_t i = 0; i + 1 < level; ++i) p[i] = (1.0 - s) * p[i] + s * p[i + 1];
  }
  return p[0];
}

}  // namespace

Bezier::Bezier(std::span<const double> control_points) : size_(control_points.size()) {
  if (size_ < 2 || size_ > kMaxDegree + 1) {
    throw std::invalid_argument("Bezier: need 2.." + std::to_string(kMaxDegree + 1) +
                                " control points, got " + std::to_string(size_));
  }
  std::copy(control_points.begin(), control_points.end(), c_.begin());
}

double Bezier::Value(double s) const { return DeCasteljau(c_, size_, std::clamp(s, 0.0, 1.0)); }

double Bezier::Derivative(double s) const {
  if (s < 0.0 || s > 1.0) return 0.0;
  // The derivative is a Bezier of degree n-1 on the scaled differences n (c_{i+1} - c_i).
  const std::size_t n = size_ - 1;
  std::array<double, kMaxDegree + 1> d{};
  for (std::size_t i = 0; i < n; ++i) d[i] = static_cast<double>(n) * (c_[i + 1] - c_[i]);
  return DeCasteljau(d, n, s);
}

}  // namespace ramone::control

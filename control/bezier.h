#pragma once

#include <array>
#include <cstddef>
#include <span>

namespace ramone::control {

// A Bezier polynomial of degree n <= kMaxDegree in the phase s:
//   y(s) = sum_{i=0..n} c_i * C(n,i) * s^i * (1-s)^(n-i).
// y(0) = c_0, y(1) = c_n, y'(0) = n (c_1 - c_0), y'(1) = n (c_n - c_{n-1}).
// Evaluation clamps s to [0, 1] (the curve is held at its ends outside the step).
// Fixed storage: evaluating never allocates.
class Bezier {
 public:
  static constexpr std::size_t kMaxDegree = 9;

  Bezier() = default;
  // Throws std::invalid_argument for fewer than 2 or more than kMaxDegree + 1 control points.
  explicit Bezier(std::span<const double> control_points);

  std::size_t degree() const { return size_ - 1; }
  std::span<const double> control_points() const { return {c_.data(), size_}; }

  // Value and derivative d/ds at s (clamped to [0, 1]; the derivative is 0 outside).
  double Value(double s) const;
  double Derivative(double s) const;

 private:
  std::array<double, kMaxDegree + 1> c_{};
  std::size_t size_ = 2;
};

}  // namespace ramone::control

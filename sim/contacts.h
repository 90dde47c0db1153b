#pragma once

namespace ramone::sim {

// Soft ground contact as a spring-damper (ODE manual, "Soft constraint and constraint
// force mixing"): for step h, stiffness k (N/m) and damping c (N s/m),
//   ERP = h k / (h k + c),   CFM = 1 / (h k + c).
// Throws std::invalid_argument when h <= 0, k <= 0 or c < 0.
struct SoftContact {
  double erp = 0.0;
  double cfm = 0.0;
};
SoftContact ErpCfm(double stiffness, double damping, double h);

}  // namespace ramone::sim

#include "sim/contacts.h"

#include <stdexcept>
#include <string>

namespace ramone::sim {

SoftContact ErpCfm(double stiffness, double damping, double h) {
  if (!(h > 0.0)) throw std::invalid_argument("contact: time step must be > 0");
  if (!(stiffness > 0.0)) throw std::invalid_argument("contact: stiffness must be > 0");
  if (!(damping >= 0.0)) throw std::invalid_argument("contact: damping must be >= 0");
  const double denom = h * stiffness + damping;
  return SoftContact{h * stiffness / denom, 1.0 / denom};
}

}  // namespace ramone::sim

#include "control/gains.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

namespace ramone::control {

GainArray GainValues(const Gains& g) {
  GainArray v{};
  for (std::size_t i = 0; i < kGainFields.size(); ++i) v[i] = g.*kGainFields[i].member;
  return v;
}

Gains GainsFromValues(std::span<const double> values) {
  if (values.size() != kGainFields.size()) {
    throw std::invalid_argument("gains: need " + std::to_string(kGainFields.size()) +
                                " values, got " + std::to_string(values.size()));
  }
  Gains g;
  for (std::size_t i = 0; i < kGainFields.size(); ++i) g.*kGainFields[i].member = values[i];
  return g;
}

Gains HandTunedGains() { return {0.10, 0.10, 120.0, 120.0}; }

void ValidateGains(const Gains& g) {
  for (const GainField& f : kGainFields) {
    const double v = g.*f.member;
    if (!(v >= 0.0 && v <= f.max)) {
      char text[96];
      std::snprintf(text, sizeof text, " = %.17g is outside [0, %g]", v, f.max);
      throw std::invalid_argument("gain " + std::string(f.name) + text);
    }
  }
}

}  // namespace ramone::control

#include "coordinator/median.h"

#include <algorithm>
#include <stdexcept>
#include <vector>

namespace ramone::coordinator {

double Median(std::span<const double> values) {
  if (values.empty()) throw std::invalid_argument("Median of no values");
  std::vector<double> v(values.begin(), values.end());
  std::sort(v.begin(), v.end());
  const std::size_t k = v.size();
  return k % 2 ? v[k / 2] : 0.5 * (v[k / 2 - 1] + v[k / 2]);
}

}  // namespace ramone::coordinator

#pragma once

#include <span>

namespace ramone::coordinator {

// The median of `values`: the middle value of the sorted values, or the mean of the two middle
// ones for an even count. NaN sorts as std::sort leaves it (the callers pass finite costs or
// +inf). Throws std::invalid_argument when `values` is empty.
double Median(std::span<const double> values);

}  // namespace ramone::coordinator

#include "coordinator/median.h"

#include <gtest/gtest.h>

#include <limits>
#include <stdexcept>
#include <vector>

namespace ramone::coordinator {
namespace {

TEST(Median, OddCountIsTheMiddleValueOfTheSortedValues) {
  const std::vector<double> v = {5.0, -1.0, 3.0, 100.0, 2.0};
  EXPECT_EQ(Median(v), 3.0);
  EXPECT_EQ(Median(std::vector<double>{7.5}), 7.5);
}

TEST(Median, EvenCountIsTheMeanOfTheTwoMiddleValues) {
  EXPECT_EQ(Median(std::vector<double>{4.0, 1.0, 3.0, 2.0}), 2.5);
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(Median(std::vector<double>{inf, 1.0, inf, 2.0}), inf);
}

TEST(Median, LeavesItsInputAloneAndRefusesNoValues) {
  const std::vector<double> v = {3.0, 1.0, 2.0};
  Median(v);
  EXPECT_EQ(v, (std::vector<double>{3.0, 1.0, 2.0}));
  EXPECT_THROW(Median(std::vector<double>{}), std::invalid_argument);
}

}  // namespace
}  // namespace ramone::coordinator

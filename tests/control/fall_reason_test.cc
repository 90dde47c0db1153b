#include "control/fall_reason.h"

#include <gtest/gtest.h>

#include <set>
#include <string>

namespace ramone::control {
namespace {

TEST(FallReason, NoFallHasAnEmptyNameAndEveryFallADistinctOne) {
  EXPECT_EQ(FallReasonName(FallReason::kNone), "");
  std::set<std::string> names;
  for (FallReason r : {FallReason::kLowBody, FallReason::kPitch, FallReason::kIllegalContact,
                       FallReason::kNonFinite, FallReason::kStall}) {
    const std::string name(FallReasonName(r));
    EXPECT_FALSE(name.empty());
    EXPECT_NE(name, "unknown");
    names.insert(name);
  }
  EXPECT_EQ(names.size(), 5u);
  // Results and the report read these names (EpisodeResult.fall_reason).
  EXPECT_EQ(FallReasonName(FallReason::kStall), "stall: no touchdown");
  EXPECT_EQ(FallReasonName(FallReason::kIllegalContact), "illegal ground contact");
}

}  // namespace
}  // namespace ramone::control

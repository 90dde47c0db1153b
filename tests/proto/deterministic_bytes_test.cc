#include "proto/deterministic_bytes.h"

#include <gtest/gtest.h>

#include "proto/model.pb.h"

namespace ramone::wire {
namespace {

TEST(DeterministicBytes, AreTheMessagesSerialisationAndEqualForEqualMessages) {
  pb::ModelParams a;
  a.set_friction(0.5);
  a.set_thigh_mass(1.5);
  pb::ModelParams b;
  b.set_thigh_mass(1.5);  // set in another order
  b.set_friction(0.5);
  EXPECT_EQ(DeterministicBytes(a), DeterministicBytes(b));
  EXPECT_EQ(DeterministicBytes(a), a.SerializeAsString());
  pb::ModelParams parsed;
  ASSERT_TRUE(parsed.ParseFromString(DeterministicBytes(a)));
  EXPECT_EQ(parsed.friction(), 0.5);
  b.set_friction(0.25);
  EXPECT_NE(DeterministicBytes(a), DeterministicBytes(b));
  EXPECT_EQ(DeterministicBytes(pb::ModelParams{}), "");
}

}  // namespace
}  // namespace ramone::wire

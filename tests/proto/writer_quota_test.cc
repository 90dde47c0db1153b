#include "proto/writer_quota.h"

#include <gtest/gtest.h>

#include <stdexcept>

namespace ramone::wire {
namespace {

TEST(WriterQuota, EachWriterMayCreateItsQuotaOfInstancesAndRepeatThem) {
  WriterQuota q(2, 16);
  EXPECT_TRUE(q.Admit(1, 100));
  EXPECT_TRUE(q.Admit(1, 101));
  EXPECT_FALSE(q.Admit(1, 102));  // a third id from the same writer
  EXPECT_TRUE(q.Admit(1, 100));   // its own ids keep coming through
  EXPECT_TRUE(q.Admit(1, 101));
  EXPECT_TRUE(q.Admit(2, 102));  // another writer has a quota of its own
  EXPECT_EQ(q.refused(), 1u);
  EXPECT_EQ(q.writers(), 2u);
}

TEST(WriterQuota, AFloodOfFreshIdsFromOneWriterCostsNoMemory) {
  WriterQuota q(4, 8);
  for (uint64_t id = 0; id < 100000; ++id) q.Admit(7, id);
  EXPECT_EQ(q.writers(), 1u);
  EXPECT_EQ(q.refused(), 100000u - 4u);
  for (uint64_t id = 0; id < 4; ++id) EXPECT_TRUE(q.Admit(7, id));
}

TEST(WriterQuota, WritersPastTheLimitAreRefusedUntilGoneOnesAreDropped) {
  WriterQuota q(1, 3);
  EXPECT_TRUE(q.Admit(1, 10));
  EXPECT_TRUE(q.Admit(2, 20));
  EXPECT_TRUE(q.Admit(3, 30));
  EXPECT_FALSE(q.Admit(4, 40));
  q.Retain({3, 1});  // writer 2 is gone
  EXPECT_EQ(q.writers(), 2u);
  EXPECT_TRUE(q.Admit(4, 40));
  EXPECT_TRUE(q.Admit(1, 10));  // remembered writers keep their ids
  EXPECT_FALSE(q.Admit(1, 11));
}

TEST(WriterQuota, BadLimitsThrow) {
  EXPECT_THROW(WriterQuota(0, 8), std::invalid_argument);
  EXPECT_THROW(WriterQuota(WriterQuota::kMaxIdsPerWriter + 1, 8), std::invalid_argument);
  EXPECT_THROW(WriterQuota(1, 0), std::invalid_argument);
}

}  // namespace
}  // namespace ramone::wire

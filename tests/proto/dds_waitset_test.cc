#include "proto/dds_waitset.h"

#include <gtest/gtest.h>

#include <chrono>
#include <memory>
#include <thread>

#include "proto/dds_channel.h"
#include "proto/dds_check.h"
#include "proto/task.pb.h"
#include "tests/proto/test_domain.h"

namespace ramone::wire {
namespace {

using Clock = std::chrono::steady_clock;

TEST(Waitset, TimesOutWithNothingTriggered) {
  Participant p(testing::TestDomain());
  Waitset ws(p);
  const auto t0 = Clock::now();
  EXPECT_TRUE(ws.Wait(DDS_MSECS(50)).empty());
  EXPECT_GE(Clock::now() - t0, std::chrono::milliseconds(45));
  EXPECT_FALSE(ws.shutdown_requested());
}

TEST(Waitset, ShutdownFromAnotherThreadWakesAnInfiniteWait) {
  Participant p(testing::TestDomain());
  Waitset ws(p);
  std::thread t([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    ws.Shutdown();
  });
  const auto tags = ws.Wait(DDS_INFINITY);
  t.join();
  ASSERT_EQ(tags.size(), 1u);
  EXPECT_EQ(tags[0], Waitset::kShutdownTag);
  EXPECT_TRUE(ws.shutdown_requested());
  // It stays triggered.
  EXPECT_EQ(ws.Wait(DDS_SECS(5)).size(), 1u);
}

TEST(Waitset, ReportsTheReaderThatHasData) {
  Participant p(testing::TestDomain());
  EnvelopeReader tasks(p, Channel::kTask, "ramone/ws");
  EnvelopeReader results(p, Channel::kResult, "ramone/ws");
  EnvelopeWriter writer(p, Channel::kResult, "ramone/ws");
  Waitset ws(p);
  ws.Attach(tasks.condition(), 1);
  ws.Attach(results.condition(), 2);
  pb::Result r;
  r.set_task_id(5);
  writer.Send("w1", 5, "job", r);
  const auto tags = ws.Wait(DDS_SECS(5));
  ASSERT_EQ(tags.size(), 1u);
  EXPECT_EQ(tags[0], 2);
  EXPECT_EQ(results.Take<pb::Result>().size(), 1u);
  // Taken: the condition is no longer triggered.
  EXPECT_TRUE(ws.Wait(DDS_MSECS(20)).empty());
}

TEST(Waitset, AGuardConditionWakesItUntilTaken) {
  Participant p(testing::TestDomain());
  GuardCondition guard(p);
  Waitset ws(p);
  ws.Attach(guard.handle(), 7);
  EXPECT_EQ(ws.attached(), 2u);
  EXPECT_TRUE(ws.Wait(DDS_MSECS(20)).empty());
  std::thread t([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    guard.Trigger();
  });
  const auto tags = ws.Wait(DDS_INFINITY);
  t.join();
  ASSERT_EQ(tags.size(), 1u);
  EXPECT_EQ(tags[0], 7);
  // It stays triggered until taken; taking lowers it.
  EXPECT_TRUE(guard.triggered());
  EXPECT_EQ(ws.Wait(DDS_SECS(5)).size(), 1u);
  EXPECT_TRUE(guard.Take());
  EXPECT_FALSE(guard.triggered());
  EXPECT_FALSE(guard.Take());
  EXPECT_TRUE(ws.Wait(DDS_MSECS(20)).empty());
  EXPECT_FALSE(ws.shutdown_requested());
}

TEST(Waitset, ADetachedConditionNoLongerWakesIt) {
  Participant p(testing::TestDomain());
  GuardCondition guard(p);
  Waitset ws(p);
  ws.Attach(guard.handle(), 3);
  ws.Detach(guard.handle());
  EXPECT_EQ(ws.attached(), 1u);
  guard.Trigger();
  EXPECT_TRUE(ws.Wait(DDS_MSECS(20)).empty());
  EXPECT_THROW(ws.Detach(guard.handle()), DdsError);
}

TEST(Waitset, AWritersMatchedConditionWakesItWhenAReaderComesAndGoes) {
  Participant p(testing::TestDomain());
  Participant other(testing::TestDomain());
  EnvelopeWriter writer(p, Channel::kTask, "ramone/ws/matched");
  Waitset ws(p);
  ws.Attach(writer.matched_condition(), 4);
  writer.TakeMatchedChange();
  EXPECT_TRUE(ws.Wait(DDS_MSECS(20)).empty());
  auto reader = std::make_unique<EnvelopeReader>(other, Channel::kTask, "ramone/ws/matched");
  // The match wakes it (discovery over loopback: allow it time, but no polling).
  auto tags = ws.Wait(DDS_SECS(10));
  ASSERT_EQ(tags.size(), 1u);
  EXPECT_EQ(tags[0], 4);
  EXPECT_TRUE(writer.TakeMatchedChange());
  EXPECT_EQ(writer.MatchedReaders(), 1u);
  // Taken: no longer triggered, although the reader is still matched.
  EXPECT_TRUE(ws.Wait(DDS_MSECS(20)).empty());
  EXPECT_FALSE(writer.TakeMatchedChange());
  // The reader going away wakes it too.
  reader.reset();
  tags = ws.Wait(DDS_SECS(10));
  ASSERT_EQ(tags.size(), 1u);
  EXPECT_EQ(tags[0], 4);
  EXPECT_TRUE(writer.TakeMatchedChange());
  EXPECT_EQ(writer.MatchedReaders(), 0u);
  // Data written does not trigger it: only the matched status is in its mask.
  EnvelopeReader same(p, Channel::kTask, "ramone/ws/matched");
  ASSERT_EQ(ws.Wait(DDS_SECS(10)).size(), 1u);
  writer.TakeMatchedChange();
  writer.SendBytes("w1", 1, "job", "x");
  EXPECT_TRUE(ws.Wait(DDS_MSECS(50)).empty());
  ws.Detach(writer.matched_condition());
}

TEST(Waitset, RejectsNegativeTags) {
  Participant p(testing::TestDomain());
  EnvelopeReader tasks(p, Channel::kTask, "ramone/ws");
  Waitset ws(p);
  EXPECT_THROW(ws.Attach(tasks.condition(), -3), std::invalid_argument);
}

}  // namespace
}  // namespace ramone::wire

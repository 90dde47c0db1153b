#include "proto/dds_waitset.h"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "proto/dds_channel.h"
#include "proto/ramone.pb.h"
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

TEST(Waitset, RejectsNegativeTags) {
  Participant p(testing::TestDomain());
  EnvelopeReader tasks(p, Channel::kTask, "ramone/ws");
  Waitset ws(p);
  EXPECT_THROW(ws.Attach(tasks.condition(), -3), std::invalid_argument);
}

}  // namespace
}  // namespace ramone::wire

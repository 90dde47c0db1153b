#include "proto/dds_channel.h"

#include <gtest/gtest.h>

#include <chrono>
#include <set>
#include <string>
#include <thread>

#include "proto/dds_waitset.h"
#include "proto/job.pb.h"
#include "proto/task.pb.h"
#include "tests/proto/test_domain.h"

namespace ramone::wire {
namespace {

// Waits until `n` samples arrived (or 5 s passed) and takes them.
template <class Msg>
std::vector<Received<Msg>> TakeN(const Participant& p, EnvelopeReader& reader, size_t n) {
  Waitset ws(p);
  ws.Attach(reader.condition(), 0);
  std::vector<Received<Msg>> all;
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (all.size() < n && std::chrono::steady_clock::now() < until) {
    ws.Wait(DDS_MSECS(100));
    for (auto& r : reader.Take<Msg>()) all.push_back(std::move(r));
  }
  return all;
}

TEST(Channel, TaskRoundTripKeepsEnvelopeAndBody) {
  Participant p(testing::TestDomain());
  EnvelopeReader reader(p, Channel::kTask, WorkerPartition("j1", "w1"));
  EnvelopeWriter writer(p, Channel::kTask, WorkerPartition("j1", "w1"));
  EXPECT_EQ(writer.MatchedReaders(), 1u);
  EXPECT_EQ(reader.MatchedWriters(), 1u);
  pb::Task t;
  t.set_task_id(42);
  t.set_job_id("j1");
  t.set_worker_id("w1");
  t.set_objective(pb::OBJECTIVE_ROSENBROCK);
  t.add_x(1.5);
  t.add_x(-0.25);
  writer.Send("w1", 42, "j1", t);
  const auto got = TakeN<pb::Task>(p, reader, 1);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_TRUE(got[0].has_data);
  EXPECT_TRUE(got[0].parsed);
  EXPECT_EQ(got[0].worker_id, "w1");
  EXPECT_EQ(got[0].task_id, 42u);
  EXPECT_EQ(got[0].job_id, "j1");
  EXPECT_EQ(got[0].body.SerializeAsString(), t.SerializeAsString());
}

TEST(Channel, KeepAllDeliversEveryTaskInOrder) {
  Participant p(testing::TestDomain());
  EnvelopeReader reader(p, Channel::kResult, JobPartition("j2"));
  EnvelopeWriter writer(p, Channel::kResult, JobPartition("j2"));
  constexpr int kN = 2000;  // more than any keep-last depth or take chunk
  for (int i = 0; i < kN; ++i) {
    pb::Result r;
    r.set_task_id(static_cast<uint64_t>(i));
    r.set_cost(i * 0.5);
    writer.Send("w1", static_cast<uint64_t>(i), "j2", r);
  }
  const auto got = TakeN<pb::Result>(p, reader, kN);
  ASSERT_EQ(got.size(), static_cast<size_t>(kN));
  for (int i = 0; i < kN; ++i) {
    EXPECT_EQ(got[i].task_id, static_cast<uint64_t>(i));
    EXPECT_EQ(got[i].body.cost(), i * 0.5);
  }
}

TEST(Channel, GarbageBodyIsReportedNotParsed) {
  Participant p(testing::TestDomain());
  EnvelopeReader reader(p, Channel::kResult, JobPartition("j3"));
  EnvelopeWriter writer(p, Channel::kResult, JobPartition("j3"));
  writer.SendBytes("evil", 7, "j3", std::string("\xff\xff\xff\xff\x0f garbage", 14));
  const auto got = TakeN<pb::Result>(p, reader, 1);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_TRUE(got[0].has_data);
  EXPECT_FALSE(got[0].parsed);
  EXPECT_EQ(got[0].worker_id, "evil");
}

TEST(Channel, PartitionsKeepJobsApart) {
  Participant p(testing::TestDomain());
  EnvelopeReader mine(p, Channel::kResult, JobPartition("mine"));
  EnvelopeWriter other(p, Channel::kResult, JobPartition("other"));
  EXPECT_EQ(other.MatchedReaders(), 0u);
  pb::Result r;
  other.Send("w", 1, "other", r);
  EnvelopeWriter own(p, Channel::kResult, JobPartition("mine"));
  own.Send("w", 2, "mine", r);
  const auto got = TakeN<pb::Result>(p, mine, 1);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].task_id, 2u);
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_TRUE(mine.Take<pb::Result>().empty());
}

TEST(Channel, DisposeShowsAsInstanceChangeWithWorkerId) {
  Participant p(testing::TestDomain());
  EnvelopeReader reader(p, Channel::kWorkerStatus, JobPartition("j4"));
  EnvelopeWriter writer(p, Channel::kWorkerStatus, JobPartition("j4"));
  pb::WorkerStatus s;
  s.set_worker_id("w9");
  s.set_slots(3);
  writer.Send("w9", 0, "j4", s);
  // Keep-last 1: a second heartbeat replaces the first before it is taken.
  s.set_free_slots(2);
  writer.Send("w9", 0, "j4", s);
  auto got = TakeN<pb::WorkerStatus>(p, reader, 1);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].body.free_slots(), 2u);
  writer.Dispose("w9");
  got = TakeN<pb::WorkerStatus>(p, reader, 1);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_FALSE(got[0].has_data);
  EXPECT_EQ(got[0].worker_id, "w9");
}

// A reader with an id quota keeps the first ids of each writer and drops its samples under any
// further id before they are stored; another writer's ids have a quota of their own.
TEST(Channel, AQuotaReaderKeepsOnlyTheFirstIdsOfEachWriter) {
  Participant p(testing::TestDomain());
  EnvelopeReader reader(p, Channel::kWorkerStatus, JobPartition("j5"), 2);
  EnvelopeWriter flood(p, Channel::kWorkerStatus, JobPartition("j5"));
  EnvelopeWriter other(p, Channel::kWorkerStatus, JobPartition("j5"));
  pb::WorkerStatus s;
  for (int i = 0; i < 50; ++i) {
    const std::string id = "id-" + std::to_string(i);
    s.set_worker_id(id);
    flood.Send(id, 0, "j5", s);
  }
  s.set_worker_id("own");
  other.Send("own", 0, "j5", s);
  const auto got = TakeN<pb::WorkerStatus>(p, reader, 3);
  std::set<std::string> ids;
  for (const auto& r : got) ids.insert(r.worker_id);
  EXPECT_EQ(ids, (std::set<std::string>{"id-0", "id-1", "own"}));
  EXPECT_EQ(reader.refused(), 48u);
  // The admitted ids keep coming through.
  s.set_worker_id("id-1");
  s.set_free_slots(5);
  flood.Send("id-1", 0, "j5", s);
  const auto again = TakeN<pb::WorkerStatus>(p, reader, 1);
  ASSERT_EQ(again.size(), 1u);
  EXPECT_EQ(again[0].worker_id, "id-1");
  EXPECT_EQ(again[0].body.free_slots(), 5u);
}

}  // namespace
}  // namespace ramone::wire

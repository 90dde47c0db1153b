#include "coordinator/worker_table.h"

#include <gtest/gtest.h>
#include <spdlog/fmt/fmt.h>

#include <string>
#include <vector>

namespace ramone::coordinator {
namespace {

using Admission = WorkerTable::Admission;
using Clock = WorkerTable::Clock;

// Time only moves when a test says so.
struct FakeClock {
  Clock::time_point t{std::chrono::hours(1)};
  void Advance(double s) {
    t += std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
  }
};

wire::ParticipantKey Key(uint8_t n) {
  wire::ParticipantKey k{};
  k[0] = n;
  return k;
}

const auto kNobodyReads = [](const wire::ParticipantKey&) { return false; };
const auto kAllRead = [](const std::string&, const wire::ParticipantKey&) { return true; };

pb::WorkerStatus Status(const std::string& id, pb::BackendKind backend = pb::BACKEND_ANALYTIC,
                        uint32_t slots = 1) {
  pb::WorkerStatus s;
  s.set_worker_id(id);
  s.set_backend(backend);
  s.set_slots(slots);
  return s;
}

pb::Task Sphere() {
  pb::Task t;
  t.set_objective(pb::OBJECTIVE_SPHERE);
  return t;
}

class WorkerTableTest : public ::testing::Test {
 protected:
  explicit WorkerTableTest(WorkerTableOptions o = {}) : table_(o, Now(), Forgot()) {}
  WorkerTable::Now Now() {
    return [this] { return clock_.t; };
  }
  std::function<void(const std::string&)> Forgot() {
    return [this](const std::string& id) { forgotten_.push_back(id); };
  }
  // A worker that announced itself from `p`, and (when `confirm`) reads its tasks.
  void Join(const std::string& id, uint8_t p, bool confirm = true,
            pb::BackendKind backend = pb::BACKEND_ANALYTIC, uint32_t slots = 1) {
    ASSERT_EQ(table_.Admit(id, Key(p), kNobodyReads), Admission::kAccepted);
    table_.Heard(id, Status(id, backend, slots));
    if (confirm) {
      table_.ConfirmReaders(
          [&id](const std::string& which, const wire::ParticipantKey&) { return which == id; });
    }
  }

  FakeClock clock_;
  std::vector<std::string> forgotten_;
  WorkerTable table_;
};

TEST_F(WorkerTableTest, AWorkerCountsAsLiveOnceItReadsItsTasks) {
  Join("w", 1, /*confirm=*/false);
  EXPECT_TRUE(table_.live("w"));
  EXPECT_EQ(table_.live_workers(), 0u);  // heard, but its reader is not its participant's yet
  EXPECT_EQ(table_.FreeCapacity("w", *table_.find("w"), Sphere(), clock_.t), 0);
  table_.ConfirmReaders(kAllRead);
  EXPECT_EQ(table_.live_workers(), 1u);
  EXPECT_EQ(table_.serving_workers(), 1u);
  EXPECT_EQ(table_.LiveBackends(), "1 BACKEND_ANALYTIC");
}

TEST_F(WorkerTableTest, StatusesUnderABoundIdFromAnotherParticipantAreImpostors) {
  Join("w", 1);
  EXPECT_EQ(table_.Admit("w", Key(2), kNobodyReads), Admission::kImpostor);
  EXPECT_EQ(table_.Admit("w", std::nullopt, kNobodyReads), Admission::kImpostor);
  EXPECT_EQ(table_.Admit("w", Key(1), kNobodyReads), Admission::kAccepted);
  EXPECT_TRUE(table_.Speaks("w", Key(1)));
  EXPECT_FALSE(table_.Speaks("w", Key(2)));
  // Once the worker is gone, a restarted one (a new participant) takes the id over.
  table_.Lose("w");
  EXPECT_EQ(table_.Admit("w", Key(3), kNobodyReads), Admission::kRebound);
  EXPECT_TRUE(table_.Speaks("w", Key(3)));
  EXPECT_EQ(table_.counts().workers_lost, 1u);
}

TEST_F(WorkerTableTest, NewIdsAreAdmittedEightPerParticipantAndThirtyTwoPerWakeUp) {
  for (int i = 0; i < 10; ++i) {
    const Admission a = table_.Admit(fmt::format("a{}", i), Key(1), kNobodyReads);
    EXPECT_EQ(a, i < 8 ? Admission::kAccepted : Admission::kDeferred) << i;
  }
  EXPECT_EQ(table_.counts().deferred, 2u);
  // Known ids are never deferred; other participants still get their share.
  EXPECT_EQ(table_.Admit("a0", Key(1), kNobodyReads), Admission::kAccepted);
  int admitted = 8;
  for (uint8_t p = 2; p < 10; ++p) {
    for (int i = 0; i < 8; ++i) {
      const Admission a = table_.Admit(fmt::format("{}-{}", p, i), Key(p), kNobodyReads);
      admitted += a == Admission::kAccepted ? 1 : 0;
    }
  }
  EXPECT_EQ(admitted, 32);
  EXPECT_EQ(table_.size(), 32u);
  // The next wake-up admits again.
  table_.StartWake();
  EXPECT_EQ(table_.Admit("a9", Key(1), kNobodyReads), Admission::kAccepted);
  EXPECT_EQ(table_.size(), 33u);
}

TEST_F(WorkerTableTest, GoneWorkersAreForgottenAfterForgetAfterS) {
  Join("w", 1);
  table_.Lose("w");
  clock_.Advance(10);  // forget_after_s: not yet (strictly longer)
  table_.ForgetGone();
  EXPECT_EQ(table_.size(), 1u);
  EXPECT_EQ(table_.NextEvent(false), clock_.t);
  clock_.Advance(0.001);
  table_.ForgetGone();
  EXPECT_EQ(table_.size(), 0u);
  EXPECT_EQ(forgotten_, std::vector<std::string>{"w"});
  EXPECT_EQ(table_.counts().forgotten, 1u);
  EXPECT_FALSE(table_.Speaks("w", Key(1)));  // the binding went with the entry
  EXPECT_EQ(table_.NextEvent(false), Clock::time_point::max());
}

TEST_F(WorkerTableTest, ALiveWorkerIsSilentAfterWorkerTimeoutS) {
  Join("w", 1);
  EXPECT_EQ(table_.NextEvent(false), clock_.t + std::chrono::seconds(2));
  clock_.Advance(2);
  EXPECT_TRUE(table_.Silent().empty());
  clock_.Advance(0.001);
  EXPECT_EQ(table_.Silent(), std::vector<std::string>{"w"});
  table_.OnAnswer("w");  // a result is a sign of life
  EXPECT_TRUE(table_.Silent().empty());
}

TEST_F(WorkerTableTest, AWorkerThatHasNotAnsweredTakesOneTaskThenSlotsTimesTasksPerSlot) {
  Join("w", 1, true, pb::BACKEND_ANALYTIC, 3);
  const pb::Task task = Sphere();
  EXPECT_EQ(table_.FreeCapacity("w", *table_.find("w"), task, clock_.t), 1);
  table_.OnAnswer("w");
  EXPECT_TRUE(table_.find("w")->proven());
  EXPECT_EQ(table_.FreeCapacity("w", *table_.find("w"), task, clock_.t), 6);  // 3 slots * 2
  pb::Task episode;
  episode.set_objective(pb::OBJECTIVE_EPISODE);
  EXPECT_EQ(table_.FreeCapacity("w", *table_.find("w"), episode, clock_.t), 0);  // not served
}

TEST_F(WorkerTableTest, ARobotWorkerTakesOneTrialAtATime) {
  Join("robot", 1, true, pb::BACKEND_ROBOT, 4);
  table_.OnAnswer("robot");
  pb::Task trial;
  trial.set_objective(pb::OBJECTIVE_EPISODE);
  trial.mutable_sim_gate()->set_passed(true);
  EXPECT_EQ(table_.FreeCapacity("robot", *table_.find("robot"), trial, clock_.t), 1);
  EXPECT_EQ(table_.robot_workers(), 1u);
}

TEST_F(WorkerTableTest, MissedDeadlinesBackOffDoublingUpToTheCapThenOneProbe) {
  Join("w", 1, true, pb::BACKEND_ANALYTIC, 4);
  table_.OnAnswer("w");
  const pb::Task task = Sphere();
  EXPECT_DOUBLE_EQ(table_.OnMissed("w", 30, clock_.t), 30);
  EXPECT_FALSE(table_.find("w")->proven());
  EXPECT_EQ(table_.FreeCapacity("w", *table_.find("w"), task, clock_.t), 0);
  EXPECT_EQ(table_.NextEvent(true), clock_.t + std::chrono::seconds(2));  // silence comes first
  table_.Heard("w", Status("w", pb::BACKEND_ANALYTIC, 4));
  clock_.Advance(29.9);
  table_.Heard("w", Status("w", pb::BACKEND_ANALYTIC, 4));
  EXPECT_EQ(table_.NextEvent(true), table_.find("w")->backoff_until);
  EXPECT_EQ(table_.NextEvent(false), clock_.t + std::chrono::seconds(2));  // no task waits
  EXPECT_EQ(table_.FreeCapacity("w", *table_.find("w"), task, clock_.t), 0);
  clock_.Advance(0.2);
  EXPECT_EQ(table_.FreeCapacity("w", *table_.find("w"), task, clock_.t), 1);  // the probe
  EXPECT_DOUBLE_EQ(table_.OnMissed("w", 30, clock_.t), 60);
  EXPECT_DOUBLE_EQ(table_.OnMissed("w", 30, clock_.t), 120);
  for (int i = 0; i < 40; ++i) table_.OnMissed("w", 30, clock_.t);
  EXPECT_DOUBLE_EQ(table_.OnMissed("w", 30, clock_.t), 600);  // max_backoff_s
  table_.OnAnswer("w");
  EXPECT_EQ(table_.FreeCapacity("w", *table_.find("w"), task, clock_.t), 8);
  EXPECT_DOUBLE_EQ(table_.OnMissed("nobody", 30, clock_.t), 0);
}

TEST_F(WorkerTableTest, InFlightTasksUseCapacityAndALostWorkerHoldsNone) {
  Join("w", 1, true, pb::BACKEND_ANALYTIC, 1);
  table_.OnAnswer("w");
  auto live = table_.LiveWorkers();
  ASSERT_EQ(live.size(), 1u);
  live[0].worker->in_flight = 2;
  EXPECT_EQ(table_.FreeCapacity("w", *table_.find("w"), Sphere(), clock_.t), 0);
  table_.Release("w");
  EXPECT_EQ(table_.FreeCapacity("w", *table_.find("w"), Sphere(), clock_.t), 1);
  table_.Lose("w");
  EXPECT_EQ(table_.find("w")->in_flight, 0u);
  EXPECT_TRUE(table_.LiveWorkers().empty());
  // It joins again with its next heartbeat, as a worker that has not answered.
  EXPECT_EQ(table_.Admit("w", Key(1), kNobodyReads), Admission::kAccepted);
  table_.Heard("w", Status("w"));
  EXPECT_EQ(table_.find("w")->answered, 0u);
  EXPECT_TRUE(table_.live("w"));
}

TEST_F(WorkerTableTest, LiveWorkersCarryHowManyIdsTheirParticipantSpeaksFor) {
  Join("a", 1);
  Join("b", 2);
  Join("c", 2);
  Join("d", 2);
  table_.Lose("d");
  const auto live = table_.LiveWorkers();
  ASSERT_EQ(live.size(), 3u);
  EXPECT_EQ(*live[0].id, "a");
  EXPECT_EQ(live[0].sharing, 1);
  EXPECT_EQ(*live[1].id, "b");
  EXPECT_EQ(live[1].sharing, 2);
  EXPECT_EQ(live[2].sharing, 2);
}

class SmallTableTest : public WorkerTableTest {
 protected:
  static WorkerTableOptions Two() {
    WorkerTableOptions o;
    o.max_workers = 2;
    return o;
  }
  SmallTableTest() : WorkerTableTest(Two()) {}
};

TEST_F(SmallTableTest, ANewIdAtAFullTableTakesThePlaceOfTheWorkerGoneLongest) {
  Join("a", 1);
  Join("b", 2);
  table_.Lose("b");
  clock_.Advance(1);
  table_.Lose("a");  // gone later than b
  EXPECT_EQ(table_.Admit("c", Key(3), kNobodyReads), Admission::kAccepted);
  EXPECT_EQ(forgotten_, std::vector<std::string>{"b"});
  EXPECT_EQ(table_.size(), 2u);
}

TEST_F(SmallTableTest, ElseOfTheUnconfirmedOneHeardFromLeastRecentlyElseItIsRefused) {
  Join("a", 1, /*confirm=*/false);
  clock_.Advance(1);
  Join("b", 2, /*confirm=*/false);
  EXPECT_EQ(table_.Admit("c", Key(3), kNobodyReads), Admission::kAccepted);
  EXPECT_EQ(forgotten_, std::vector<std::string>{"a"});
  table_.Heard("c", Status("c"));
  table_.ConfirmReaders(kAllRead);  // b and c confirmed: nobody may be replaced
  EXPECT_EQ(table_.Admit("d", Key(4), kNobodyReads), Admission::kRefused);
  EXPECT_EQ(table_.counts().refused, 1u);
  EXPECT_EQ(table_.counts().forgotten, 1u);
  EXPECT_EQ(table_.live_workers(), 2u);
}

TEST(TaskServedBy, RobotTrialsGoToRobotsEpisodesToSimsTestFunctionsToAnalytic) {
  pb::Task trial;
  trial.set_objective(pb::OBJECTIVE_EPISODE);
  trial.mutable_sim_gate()->set_passed(true);
  EXPECT_TRUE(TaskServedBy(pb::BACKEND_ROBOT, trial));
  EXPECT_FALSE(TaskServedBy(pb::BACKEND_SIM, trial));
  EXPECT_TRUE(BackendServes(pb::BACKEND_ROBOT, pb::OBJECTIVE_EPISODE));
  EXPECT_FALSE(BackendServes(pb::BACKEND_ROBOT, pb::OBJECTIVE_GAIT_DESIGN));
  EXPECT_TRUE(TaskServedBy(pb::BACKEND_ANALYTIC, Sphere()));
}

}  // namespace
}  // namespace ramone::coordinator

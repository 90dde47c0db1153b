#include "coordinator/worker_binding.h"

#include <gtest/gtest.h>

namespace ramone::coordinator {
namespace {

using Verdict = WorkerBindings::Verdict;

wire::ParticipantKey Key(uint8_t n) {
  wire::ParticipantKey k{};
  k[0] = n;
  k[15] = static_cast<uint8_t>(255 - n);
  return k;
}

const auto kNobodyConfirms = [](const wire::ParticipantKey&) { return false; };

TEST(WorkerBindings, FirstAnnouncementBindsAndOnlyTheBoundParticipantIsAccepted) {
  WorkerBindings b;
  EXPECT_EQ(b.OnStatus("w1", Key(1), false, kNobodyConfirms), Verdict::kBound);
  EXPECT_EQ(b.OnStatus("w1", Key(1), true, kNobodyConfirms), Verdict::kSame);
  EXPECT_TRUE(b.Accepts("w1", Key(1)));
  EXPECT_FALSE(b.Accepts("w1", Key(2)));
  EXPECT_FALSE(b.Accepts("w1", std::nullopt));
  EXPECT_FALSE(b.Accepts("w2", Key(1)));  // no binding for w2 at all
  EXPECT_EQ(b.participant("w1"), Key(1));
  EXPECT_EQ(b.participant("w2"), std::nullopt);
}

TEST(WorkerBindings, AnotherParticipantUnderALiveIdIsAnImpostor) {
  WorkerBindings b;
  b.OnStatus("w1", Key(1), false, kNobodyConfirms);
  EXPECT_EQ(b.OnStatus("w1", Key(2), true, kNobodyConfirms), Verdict::kImpostor);
  EXPECT_TRUE(b.Accepts("w1", Key(1)));
  EXPECT_FALSE(b.Accepts("w1", Key(2)));
}

TEST(WorkerBindings, UnknownSenderIsNeverBound) {
  WorkerBindings b;
  EXPECT_EQ(b.OnStatus("w1", std::nullopt, false, kNobodyConfirms), Verdict::kImpostor);
  EXPECT_EQ(b.size(), 0u);
}

TEST(WorkerBindings, ALostWorkersIdIsTakenByTheNextAnnouncement) {
  WorkerBindings b;
  b.OnStatus("w1", Key(1), false, kNobodyConfirms);
  b.Confirm("w1");
  // The worker restarted: new participant, the evaluator counts the id as not live.
  EXPECT_EQ(b.OnStatus("w1", Key(3), false, kNobodyConfirms), Verdict::kRebound);
  EXPECT_FALSE(b.confirmed("w1"));
  EXPECT_TRUE(b.Accepts("w1", Key(3)));
  EXPECT_FALSE(b.Accepts("w1", Key(1)));
}

TEST(WorkerBindings, AConfirmedParticipantTakesTheIdFromAnUnconfirmedOne) {
  WorkerBindings b;
  b.OnStatus("w1", Key(9), false, kNobodyConfirms);  // announced first, but cannot read w1's tasks
  const auto only_key1 = [](const wire::ParticipantKey& p) { return p == Key(1); };
  EXPECT_EQ(b.OnStatus("w1", Key(1), true, only_key1), Verdict::kRebound);
  EXPECT_TRUE(b.confirmed("w1"));
  EXPECT_TRUE(b.Accepts("w1", Key(1)));
  // Once confirmed, nobody takes it over while it is live, whatever they claim.
  const auto everyone = [](const wire::ParticipantKey&) { return true; };
  EXPECT_EQ(b.OnStatus("w1", Key(9), true, everyone), Verdict::kImpostor);
}

TEST(WorkerBindings, AnUnconfirmedSenderCannotTakeALiveId) {
  WorkerBindings b;
  b.OnStatus("w1", Key(1), false, kNobodyConfirms);
  EXPECT_EQ(b.OnStatus("w1", Key(2), true, kNobodyConfirms), Verdict::kImpostor);
  EXPECT_EQ(b.participant("w1"), Key(1));
}

TEST(WorkerBindings, ForgetAndNames) {
  WorkerBindings b;
  b.OnStatus("w1", Key(1), false, kNobodyConfirms);
  b.OnStatus("w2", Key(2), false, kNobodyConfirms);
  EXPECT_EQ(b.size(), 2u);
  b.Forget("w1");
  EXPECT_EQ(b.size(), 1u);
  EXPECT_FALSE(b.Accepts("w1", Key(1)));
  EXPECT_STREQ(VerdictName(Verdict::kImpostor), "impostor");
  EXPECT_STREQ(VerdictName(Verdict::kBound), "bound");
}

}  // namespace
}  // namespace ramone::coordinator

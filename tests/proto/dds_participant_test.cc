#include "proto/dds_participant.h"

#include <gtest/gtest.h>

#include "proto/dds_check.h"
#include "tests/proto/test_domain.h"

namespace ramone::wire {
namespace {

TEST(Participant, CreatesTheThreeTopics) {
  Participant p(testing::TestDomain());
  EXPECT_GT(p.handle(), 0);
  for (Channel c : {Channel::kWorkerStatus, Channel::kTask, Channel::kResult}) {
    EXPECT_GT(p.topic(c), 0);
    char name[64];
    Check(dds_get_name(p.topic(c), name, sizeof(name)), "dds_get_name");
    EXPECT_STREQ(name, TopicName(c));
  }
}

TEST(Participant, DeletesEverythingWithIt) {
  dds_entity_t writer = 0;
  {
    Participant p(testing::TestDomain());
    writer = p.CreateWriter(Channel::kTask, "ramone/test");
    EXPECT_GT(writer, 0);
  }
  // The writer went with the participant.
  EXPECT_LT(dds_get_parent(writer), 0);
}

TEST(Participant, RejectsADomainOutOfRange) { EXPECT_THROW(Participant p(4000000000u), DdsError); }

TEST(Participant, EndpointsCarryTheChannelQos) {
  Participant p(testing::TestDomain());
  const dds_entity_t task_writer = p.CreateWriter(Channel::kTask, "ramone/q");
  const dds_entity_t status_reader = p.CreateReader(Channel::kWorkerStatus, "ramone/q");
  dds_qos_t* qos = dds_create_qos();
  Check(dds_get_qos(task_writer, qos), "dds_get_qos");
  dds_history_kind_t hist;
  int32_t depth = 0;
  ASSERT_TRUE(dds_qget_history(qos, &hist, &depth));
  EXPECT_EQ(hist, DDS_HISTORY_KEEP_ALL);
  dds_reliability_kind_t rel;
  dds_duration_t blocking = 0;
  ASSERT_TRUE(dds_qget_reliability(qos, &rel, &blocking));
  EXPECT_EQ(rel, DDS_RELIABILITY_RELIABLE);

  Check(dds_get_qos(status_reader, qos), "dds_get_qos");
  ASSERT_TRUE(dds_qget_history(qos, &hist, &depth));
  EXPECT_EQ(hist, DDS_HISTORY_KEEP_LAST);
  EXPECT_EQ(depth, 1);
  dds_duration_t deadline = 0;
  ASSERT_TRUE(dds_qget_deadline(qos, &deadline));
  EXPECT_EQ(deadline, DDS_MSECS(kStatusDeadlineMs));
  dds_liveliness_kind_t live;
  dds_duration_t lease = 0;
  ASSERT_TRUE(dds_qget_liveliness(qos, &live, &lease));
  EXPECT_EQ(lease, DDS_MSECS(kLivelinessLeaseMs));

  // The partition sits on the subscriber.
  Check(dds_get_qos(dds_get_parent(status_reader), qos), "dds_get_qos");
  uint32_t n = 0;
  char** ps = nullptr;
  ASSERT_TRUE(dds_qget_partition(qos, &n, &ps));
  ASSERT_EQ(n, 1u);
  EXPECT_STREQ(ps[0], "ramone/q");
  dds_free(ps[0]);
  dds_free(ps);
  dds_delete_qos(qos);
}

TEST(Partitions, NamesAndValidation) {
  EXPECT_EQ(JobPartition("rosen-4d"), "ramone/rosen-4d");
  EXPECT_EQ(WorkerPartition("rosen-4d", "host:123"), "ramone/rosen-4d/host:123");
  EXPECT_THROW(JobPartition(""), std::invalid_argument);
  EXPECT_THROW(JobPartition("a*"), std::invalid_argument);
  EXPECT_THROW(WorkerPartition("job", "w/1"), std::invalid_argument);
  EXPECT_THROW(JobPartition(std::string(65, 'a')), std::invalid_argument);
  try {
    WorkerPartition("job", "w?");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("worker id"), std::string::npos);
  }
}

}  // namespace
}  // namespace ramone::wire

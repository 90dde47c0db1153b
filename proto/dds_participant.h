#pragma once

#include <cstdint>
#include <string>

#include "dds/dds.h"

namespace ramone::wire {

// The three topics of the service; every one carries ramone::wire::Envelope.
//   kWorkerStatus  worker -> coordinator, heartbeat, body pb::WorkerStatus
//   kTask          coordinator -> one worker, body pb::Task
//   kResult        worker -> coordinator, body pb::Result
enum class Channel { kWorkerStatus, kTask, kResult };

// Topic name on the wire ("ramone_worker_status", "ramone_task", "ramone_result").
const char* TopicName(Channel channel);

// QoS of every channel, in one place (Participant::CreateWriter/CreateReader):
//   all writers: reliable (a writer blocks at most kMaxBlockingMs); all: volatile durability.
//   kTask, kResult: history keep-all, so no task or result is ever overwritten.
//   kWorkerStatus: history keep-last 1 per worker, deadline kStatusDeadlineMs
//     (workers heartbeat every kHeartbeatPeriodMs), automatic liveliness with a
//     lease of kLivelinessLeaseMs.
// Readers keep bounded state whatever the writers send (Cyclone's resource limits):
//   kWorkerStatus readers: best effort (a lost heartbeat is followed by the next one; a reliable
//     reader that refuses a sample makes Cyclone's receive thread retry it until it is taken,
//     which a writer holding the instances would make forever), at most kMaxReaderInstances
//     instances of one sample each; a sample under a new id past that is dropped.
//   kResult readers: at most kMaxReaderInstances instances (each instance keeps all its samples
//     until they are taken).
// Instances created by samples with data are bounded tighter per writer by the readers'
// WriterQuota (EnvelopeReader); the instance limit bounds the rest (disposals of new ids).
//   kTask readers: no limits (a worker reads its own partition).
inline constexpr int64_t kMaxBlockingMs = 1000;
inline constexpr int32_t kMaxReaderInstances = 8192;
inline constexpr int64_t kHeartbeatPeriodMs = 250;
inline constexpr int64_t kStatusDeadlineMs = 1000;
inline constexpr int64_t kLivelinessLeaseMs = 2000;

// Ids that go into partition names: 1..64 characters of [A-Za-z0-9_.:-], so no
// partition wildcard ('*', '?') and no separator ('/') can appear. Throws
// std::invalid_argument naming `field` otherwise.
void ValidateId(const std::string& id, const char* field);

// Partitions: one per job for worker statuses ("ramone/<job>"), and one per worker of a job for
// its tasks and its results ("ramone/<job>/<worker>"), so that two jobs on one domain never mix,
// a worker receives only the tasks addressed to it, and under DDS Security only the holder of a
// worker's certificate may read its tasks or write its results (scripts/make-certs).
// WorkerPartitions(job) ("ramone/<job>/*") is the pattern a reader of every worker's partition
// (the coordinator's result reader) subscribes to.
std::string JobPartition(const std::string& job_id);
std::string WorkerPartition(const std::string& job_id, const std::string& worker_id);
std::string WorkerPartitions(const std::string& job_id);

// The one owner of a domain participant and of the three topics. Every entity
// created from it (publishers, writers, readers, conditions, waitsets) is its
// child and is deleted with it. Throws DdsError when Cyclone DDS refuses (for
// example a bad CYCLONEDDS_URI or a domain id out of range).
class Participant {
 public:
  explicit Participant(uint32_t domain_id);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  dds_entity_t handle() const { return participant_; }
  uint32_t domain_id() const { return domain_id_; }
  dds_entity_t topic(Channel channel) const;

  // A publisher in `partition` with one writer of `channel` (its QoS above).
  // Returns the writer; deleting the writer's publisher (dds_get_parent) deletes both.
  dds_entity_t CreateWriter(Channel channel, const std::string& partition) const;
  // A subscriber in `partition` with one reader of `channel`. Returns the reader.
  dds_entity_t CreateReader(Channel channel, const std::string& partition) const;

 private:
  uint32_t domain_id_;
  dds_entity_t participant_;
  dds_entity_t status_topic_;
  dds_entity_t task_topic_;
  dds_entity_t result_topic_;
};

}  // namespace ramone::wire

#include "proto/dds_participant.h"

#include <memory>
#include <stdexcept>

#include "proto/dds_check.h"
#include "proto/envelope.h"

namespace ramone::wire {

namespace {

struct QosDeleter {
  void operator()(dds_qos_t* qos) const { dds_delete_qos(qos); }
};
using Qos = std::unique_ptr<dds_qos_t, QosDeleter>;

Qos NewQos() {
  Qos qos(dds_create_qos());
  if (!qos) throw DdsError("dds_create_qos", DDS_RETCODE_OUT_OF_RESOURCES);
  return qos;
}

// The endpoint QoS of a channel; readers and writers use the same one so they always match.
Qos ChannelQos(Channel channel) {
  Qos qos = NewQos();
  dds_qset_reliability(qos.get(), DDS_RELIABILITY_RELIABLE, DDS_MSECS(kMaxBlockingMs));
  dds_qset_durability(qos.get(), DDS_DURABILITY_VOLATILE);
  if (channel == Channel::kWorkerStatus) {
    dds_qset_history(qos.get(), DDS_HISTORY_KEEP_LAST, 1);
    dds_qset_deadline(qos.get(), DDS_MSECS(kStatusDeadlineMs));
    dds_qset_liveliness(qos.get(), DDS_LIVELINESS_AUTOMATIC, DDS_MSECS(kLivelinessLeaseMs));
  } else {
    dds_qset_history(qos.get(), DDS_HISTORY_KEEP_ALL, DDS_LENGTH_UNLIMITED);
    dds_qset_resource_limits(qos.get(), DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED,
                             DDS_LENGTH_UNLIMITED);
  }
  return qos;
}

// A reader's QoS: its channel's, with the bounds described in the header.
Qos ReaderQos(Channel channel) {
  Qos qos = ChannelQos(channel);
  if (channel == Channel::kWorkerStatus) {
    dds_qset_reliability(qos.get(), DDS_RELIABILITY_BEST_EFFORT, 0);
    dds_qset_resource_limits(qos.get(), kMaxReaderInstances, kMaxReaderInstances, 1);
  } else if (channel == Channel::kResult) {
    dds_qset_resource_limits(qos.get(), DDS_LENGTH_UNLIMITED, kMaxReaderInstances,
                             DDS_LENGTH_UNLIMITED);
  }
  return qos;
}

Qos PartitionQos(const std::string& partition) {
  Qos qos = NewQos();
  dds_qset_partition1(qos.get(), partition.c_str());
  return qos;
}

}  // namespace

const char* TopicName(Channel channel) {
  switch (channel) {
    case Channel::kWorkerStatus:
      return "ramone_worker_status";
    case Channel::kTask:
      return "ramone_task";
    case Channel::kResult:
      return "ramone_result";
  }
  throw std::logic_error("TopicName: unknown channel");
}

void ValidateId(const std::string& id, const char* field) {
  if (id.empty() || id.size() > 64) {
    throw std::invalid_argument(std::string(field) + ": must be 1 to 64 characters, got \"" + id +
                                "\"");
  }
  for (char c : id) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '.' || c == ':' || c == '-';
    if (!ok) {
      throw std::invalid_argument(std::string(field) + ": only [A-Za-z0-9_.:-] allowed, got \"" +
                                  id + "\"");
    }
  }
}

std::string JobPartition(const std::string& job_id) {
  ValidateId(job_id, "job id");
  return "ramone/" + job_id;
}

std::string WorkerPartition(const std::string& job_id, const std::string& worker_id) {
  ValidateId(worker_id, "worker id");
  return JobPartition(job_id) + "/" + worker_id;
}

std::string WorkerPartitions(const std::string& job_id) { return JobPartition(job_id) + "/*"; }

Participant::Participant(uint32_t domain_id) : domain_id_(domain_id) {
  participant_ =
      Check(dds_create_participant(domain_id, nullptr, nullptr), "dds_create_participant");
  try {
    // Topic QoS stays at the defaults; the endpoints carry the channel QoS.
    status_topic_ = Check(dds_create_topic(participant_, &ramone_wire_Envelope_desc,
                                           TopicName(Channel::kWorkerStatus), nullptr, nullptr),
                          "dds_create_topic(ramone_worker_status)");
    task_topic_ = Check(dds_create_topic(participant_, &ramone_wire_Envelope_desc,
                                         TopicName(Channel::kTask), nullptr, nullptr),
                        "dds_create_topic(ramone_task)");
    result_topic_ = Check(dds_create_topic(participant_, &ramone_wire_Envelope_desc,
                                           TopicName(Channel::kResult), nullptr, nullptr),
                          "dds_create_topic(ramone_result)");
  } catch (...) {
    dds_delete(participant_);
    throw;
  }
}

Participant::~Participant() { dds_delete(participant_); }

dds_entity_t Participant::topic(Channel channel) const {
  switch (channel) {
    case Channel::kWorkerStatus:
      return status_topic_;
    case Channel::kTask:
      return task_topic_;
    case Channel::kResult:
      return result_topic_;
  }
  throw std::logic_error("Participant::topic: unknown channel");
}

dds_entity_t Participant::CreateWriter(Channel channel, const std::string& partition) const {
  const Qos pub_qos = PartitionQos(partition);
  const dds_entity_t publisher =
      Check(dds_create_publisher(participant_, pub_qos.get(), nullptr), "dds_create_publisher");
  const Qos qos = ChannelQos(channel);
  try {
    return Check(dds_create_writer(publisher, topic(channel), qos.get(), nullptr),
                 "dds_create_writer");
  } catch (...) {
    dds_delete(publisher);
    throw;
  }
}

dds_entity_t Participant::CreateReader(Channel channel, const std::string& partition) const {
  const Qos sub_qos = PartitionQos(partition);
  const dds_entity_t subscriber =
      Check(dds_create_subscriber(participant_, sub_qos.get(), nullptr), "dds_create_subscriber");
  const Qos qos = ReaderQos(channel);
  try {
    return Check(dds_create_reader(subscriber, topic(channel), qos.get(), nullptr),
                 "dds_create_reader");
  } catch (...) {
    dds_delete(subscriber);
    throw;
  }
}

}  // namespace ramone::wire

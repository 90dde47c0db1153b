#pragma once

#include <google/protobuf/message_lite.h>

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "dds/dds.h"
#include "proto/dds_participant.h"
#include "proto/participant_key.h"
#include "proto/writer_quota.h"

namespace ramone::wire {

// One sample taken from a channel, envelope fields copied out.
//   has_data == false: no sample but a change of the worker's instance (its writer
//     disposed it on a clean exit, or the writer is gone: lease expired); only
//     worker_id is meaningful.
//   has_data == true, parsed == false: the body is not a valid Msg (count it, drop it).
template <class Msg>
struct Received {
  std::string worker_id;
  uint64_t task_id = 0;
  std::string job_id;
  bool has_data = false;
  bool parsed = false;
  Msg body;
  // The writer that sent (or, when has_data == false, disposed or unregistered) it; give it to
  // EnvelopeReader::SenderOf to learn the writer's participant.
  dds_instance_handle_t publication = 0;
};

// Raw form of Received, before the body is parsed.
struct RawSample {
  std::string worker_id;
  uint64_t task_id = 0;
  std::string job_id;
  bool has_data = false;
  std::string body;
  dds_instance_handle_t publication = 0;  // as in Received
};

// A writer of one channel in one partition. Send serializes a Protobuf body into
// an Envelope and writes it (reliable; blocks at most kMaxBlockingMs when the
// readers fall behind, then throws DdsError). Thread-safe, as dds_write is.
class EnvelopeWriter {
 public:
  EnvelopeWriter(const Participant& participant, Channel channel, const std::string& partition);
  ~EnvelopeWriter();
  EnvelopeWriter(const EnvelopeWriter&) = delete;
  EnvelopeWriter& operator=(const EnvelopeWriter&) = delete;

  void Send(const std::string& worker_id, uint64_t task_id, const std::string& job_id,
            const google::protobuf::MessageLite& body);
  // Writes `body` as it is, valid Protobuf or not (tests and fault injection use it).
  void SendBytes(const std::string& worker_id, uint64_t task_id, const std::string& job_id,
                 const std::string& body);
  // Disposes the instance of `worker_id`: readers see has_data == false at once.
  void Dispose(const std::string& worker_id);
  // Readers currently matched (dds_get_publication_matched_status().current_count).
  uint32_t MatchedReaders() const;
  // Whether one of the matched readers belongs to `participant`.
  bool HasMatchedReaderOf(const ParticipantKey& participant) const;
  // The writer as a condition for a Waitset: its status mask is set to publication-matched (and
  // nothing else), so it is triggered from the moment a reader matches or unmatches until
  // TakeMatchedChange(). Detach it from the waitset before deleting the writer.
  dds_entity_t matched_condition();
  // Whether the matched readers changed since the last call; resets the trigger.
  bool TakeMatchedChange();

 private:
  dds_entity_t writer_;
  dds_entity_t publisher_;
};

// A reader of one channel in one partition, with a read condition that is
// triggered while anything waits to be taken (attach it to a Waitset).
//
// ids_per_writer > 0 bounds what writers can make the reader keep (the coordinator's status and
// result readers): each writer may create at most that many instances (worker ids) in it, and its
// samples under any further id are dropped before Cyclone stores them (WriterQuota, installed as
// the channel topic's content filter: one such reader per channel and participant, since the
// filter belongs to the participant's topic). refused() counts them. The reader's QoS adds
// Cyclone's resource limits in any case (Participant::CreateReader).
class EnvelopeReader {
 public:
  EnvelopeReader(const Participant& participant, Channel channel, const std::string& partition,
                 uint32_t ids_per_writer = 0);
  ~EnvelopeReader();
  EnvelopeReader(const EnvelopeReader&) = delete;
  EnvelopeReader& operator=(const EnvelopeReader&) = delete;

  dds_entity_t condition() const { return condition_; }
  // Writers currently matched (dds_get_subscription_matched_status().current_count).
  uint32_t MatchedWriters() const;
  // Samples dropped by the writers' id quota so far (0 without one).
  uint64_t refused() const { return quota_ ? quota_->refused() : 0; }

  // Takes up to `max` waiting samples (never blocks).
  std::vector<RawSample> TakeRaw(uint32_t max = 256);

  // The participant of the writer `publication` (a sample's Received::publication), from the
  // reader's matched publications; remembered, so that it is still known after the writer is
  // gone (an unregistration after a lost lease). nullopt when the writer was never matched
  // while this reader looked (a writer that appeared and vanished between two takes).
  std::optional<ParticipantKey> SenderOf(dds_instance_handle_t publication);
  // The partition of the writer `publication` ("" when it is in none or in several),
  // remembered as SenderOf's participant.
  // Under DDS Security the signed permissions decide who may create a writer there.
  std::optional<std::string> PartitionOf(dds_instance_handle_t publication);

  // TakeRaw, with each body parsed as Msg.
  template <class Msg>
  std::vector<Received<Msg>> Take(uint32_t max = 256) {
    std::vector<Received<Msg>> out;
    for (RawSample& raw : TakeRaw(max)) {
      Received<Msg>& r = out.emplace_back();
      r.worker_id = std::move(raw.worker_id);
      r.task_id = raw.task_id;
      r.job_id = std::move(raw.job_id);
      r.has_data = raw.has_data;
      r.publication = raw.publication;
      if (raw.has_data) r.parsed = r.body.ParseFromString(raw.body);
    }
    return out;
  }

 private:
  // Drops the quota of writers no longer matched, when it holds many more than are matched.
  void PruneQuota();

  std::unique_ptr<WriterQuota> quota_;  // outlives the filter that points to it
  dds_entity_t topic_;
  dds_entity_t reader_ = 0;
  dds_entity_t subscriber_ = 0;
  dds_entity_t condition_ = 0;
  struct Sender {
    ParticipantKey participant;
    std::string partition;
  };
  // The matched publication's data, remembered (bounded, see SenderOf).
  const Sender* Remember(dds_instance_handle_t publication);
  std::unordered_map<dds_instance_handle_t, Sender> senders_;
};

}  // namespace ramone::wire

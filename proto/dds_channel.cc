#include "proto/dds_channel.h"

#include <algorithm>
#include <cstring>

#include "proto/dds_check.h"
#include "proto/envelope.h"

namespace ramone::wire {

namespace {

// An Envelope pointing into caller-owned strings; valid while they live.
ramone_wire_Envelope View(const std::string& worker_id, uint64_t task_id, const std::string& job_id,
                          const std::string& body) {
  ramone_wire_Envelope e{};
  e.worker_id = const_cast<char*>(worker_id.c_str());
  e.task_id = task_id;
  e.job_id = const_cast<char*>(job_id.c_str());
  e.body._length = static_cast<uint32_t>(body.size());
  e.body._maximum = e.body._length;
  e.body._buffer = reinterpret_cast<uint8_t*>(const_cast<char*>(body.data()));
  e.body._release = false;
  return e;
}

ParticipantKey KeyOf(const dds_guid_t& guid) {
  ParticipantKey key;
  static_assert(sizeof(guid.v) == key.size());
  std::memcpy(key.data(), guid.v, key.size());
  return key;
}

// At most this many writers are remembered per reader (a few per worker); beyond it the
// memory is dropped and rebuilt from the matched publications.
constexpr size_t kMaxRememberedSenders = 4096;

// The content filter of a reader with a WriterQuota: called by Cyclone, on its receive thread,
// for every sample with data before it is stored (and before a new instance is created for it).
bool AdmitByWriter(const dds_sample_info_t* info, void* quota) {
  return static_cast<WriterQuota*>(quota)->Admit(info->publication_handle, info->instance_handle);
}

}  // namespace

EnvelopeWriter::EnvelopeWriter(const Participant& participant, Channel channel,
                               const std::string& partition)
    : writer_(participant.CreateWriter(channel, partition)),
      publisher_(Check(dds_get_parent(writer_), "dds_get_parent")) {}

EnvelopeWriter::~EnvelopeWriter() { dds_delete(publisher_); }

void EnvelopeWriter::Send(const std::string& worker_id, uint64_t task_id, const std::string& job_id,
                          const google::protobuf::MessageLite& body) {
  std::string bytes;
  if (!body.SerializeToString(&bytes)) {
    throw std::runtime_error("EnvelopeWriter::Send: cannot serialize " + body.GetTypeName());
  }
  SendBytes(worker_id, task_id, job_id, bytes);
}

void EnvelopeWriter::SendBytes(const std::string& worker_id, uint64_t task_id,
                               const std::string& job_id, const std::string& body) {
  const ramone_wire_Envelope e = View(worker_id, task_id, job_id, body);
  Check(dds_write(writer_, &e), "dds_write");
}

void EnvelopeWriter::Dispose(const std::string& worker_id) {
  const std::string empty;
  const ramone_wire_Envelope e = View(worker_id, 0, empty, empty);
  Check(dds_dispose(writer_, &e), "dds_dispose");
}

uint32_t EnvelopeWriter::MatchedReaders() const {
  dds_publication_matched_status_t status;
  Check(dds_get_publication_matched_status(writer_, &status), "dds_get_publication_matched_status");
  return status.current_count;
}

bool EnvelopeWriter::HasMatchedReaderOf(const ParticipantKey& participant) const {
  const uint32_t n = MatchedReaders();
  if (n == 0) return false;
  std::vector<dds_instance_handle_t> handles(n + 8);
  const int32_t got = Check(dds_get_matched_subscriptions(writer_, handles.data(), handles.size()),
                            "dds_get_matched_subscriptions");
  for (int32_t i = 0; i < std::min<int32_t>(got, static_cast<int32_t>(handles.size())); ++i) {
    dds_builtintopic_endpoint_t* e = dds_get_matched_subscription_data(writer_, handles[i]);
    if (e == nullptr) continue;  // unmatched meanwhile
    const bool same = KeyOf(e->participant_key) == participant;
    dds_builtintopic_free_endpoint(e);
    if (same) return true;
  }
  return false;
}

dds_entity_t EnvelopeWriter::matched_condition() {
  Check(dds_set_status_mask(writer_, DDS_PUBLICATION_MATCHED_STATUS), "dds_set_status_mask");
  return writer_;
}

bool EnvelopeWriter::TakeMatchedChange() {
  uint32_t status = 0;
  Check(dds_take_status(writer_, &status, DDS_PUBLICATION_MATCHED_STATUS), "dds_take_status");
  return (status & DDS_PUBLICATION_MATCHED_STATUS) != 0;
}

EnvelopeReader::EnvelopeReader(const Participant& participant, Channel channel,
                               const std::string& partition, uint32_t ids_per_writer)
    : quota_(ids_per_writer == 0
                 ? nullptr
                 : std::make_unique<WriterQuota>(ids_per_writer, kMaxReaderInstances)),
      topic_(participant.topic(channel)) {
  if (quota_) {
    // Before the reader exists, so that no sample is stored unfiltered.
    dds_topic_filter filter{};
    filter.mode = DDS_TOPIC_FILTER_SAMPLEINFO_ARG;
    filter.f.sampleinfo_arg = &AdmitByWriter;
    filter.arg = quota_.get();
    Check(dds_set_topic_filter_extended(topic_, &filter), "dds_set_topic_filter_extended");
  }
  try {
    reader_ = participant.CreateReader(channel, partition);
    subscriber_ = Check(dds_get_parent(reader_), "dds_get_parent");
    condition_ =
        Check(dds_create_readcondition(reader_, DDS_ANY_STATE), "dds_create_readcondition");
  } catch (...) {
    if (reader_ > 0) dds_delete(dds_get_parent(reader_));
    if (quota_) {
      dds_topic_filter none{};
      dds_set_topic_filter_extended(topic_, &none);
    }
    throw;
  }
}

EnvelopeReader::~EnvelopeReader() {
  dds_delete(subscriber_);
  // The reader is gone, so nothing calls the filter any more: remove it before the quota goes.
  if (quota_) {
    dds_topic_filter none{};
    none.mode = DDS_TOPIC_FILTER_NONE;
    dds_set_topic_filter_extended(topic_, &none);
  }
}

void EnvelopeReader::PruneQuota() {
  const uint32_t matched = MatchedWriters();
  if (quota_->writers() <= 2 * static_cast<size_t>(matched) + 64) return;
  std::vector<dds_instance_handle_t> live(matched + 64);
  const int32_t n = Check(dds_get_matched_publications(reader_, live.data(), live.size()),
                          "dds_get_matched_publications");
  live.resize(std::min<size_t>(static_cast<size_t>(std::max(n, 0)), live.size()));
  quota_->Retain(std::vector<uint64_t>(live.begin(), live.end()));
}

uint32_t EnvelopeReader::MatchedWriters() const {
  dds_subscription_matched_status_t status;
  Check(dds_get_subscription_matched_status(reader_, &status),
        "dds_get_subscription_matched_status");
  return status.current_count;
}

std::vector<RawSample> EnvelopeReader::TakeRaw(uint32_t max) {
  if (quota_) PruneQuota();
  constexpr uint32_t kChunk = 64;
  std::vector<RawSample> out;
  void* samples[kChunk];
  dds_sample_info_t infos[kChunk];
  while (out.size() < max) {
    const uint32_t want = std::min<uint32_t>(kChunk, max - static_cast<uint32_t>(out.size()));
    samples[0] = nullptr;  // loan the samples from the reader
    const int32_t n = Check(dds_take(reader_, samples, infos, want, want), "dds_take");
    for (int32_t i = 0; i < n; ++i) {
      const auto* e = static_cast<const ramone_wire_Envelope*>(samples[i]);
      RawSample& s = out.emplace_back();
      if (e->worker_id != nullptr) s.worker_id = e->worker_id;
      s.has_data = infos[i].valid_data;
      s.publication = infos[i].publication_handle;
      if (!s.has_data) continue;
      s.task_id = e->task_id;
      if (e->job_id != nullptr) s.job_id = e->job_id;
      if (e->body._buffer != nullptr) {
        s.body.assign(reinterpret_cast<const char*>(e->body._buffer), e->body._length);
      }
    }
    if (n > 0) Check(dds_return_loan(reader_, samples, n), "dds_return_loan");
    if (static_cast<uint32_t>(n) < want) break;
  }
  return out;
}

}  // namespace ramone::wire

namespace ramone::wire {

const EnvelopeReader::Sender* EnvelopeReader::Remember(dds_instance_handle_t publication) {
  if (publication == 0) return nullptr;
  auto it = senders_.find(publication);
  if (it != senders_.end()) return &it->second;
  dds_builtintopic_endpoint_t* e = dds_get_matched_publication_data(reader_, publication);
  if (e == nullptr) return nullptr;
  Sender sender{KeyOf(e->participant_key), {}};
  uint32_t n = 0;
  char** partitions = nullptr;
  if (e->qos != nullptr && dds_qget_partition(e->qos, &n, &partitions)) {
    // One partition only: a writer in several would be taken for the first one's owner.
    if (n == 1 && partitions[0] != nullptr) sender.partition = partitions[0];
    for (uint32_t i = 0; i < n; ++i) dds_free(partitions[i]);
    dds_free(partitions);
  }
  dds_builtintopic_free_endpoint(e);
  if (senders_.size() >= kMaxRememberedSenders) senders_.clear();
  return &senders_.emplace(publication, std::move(sender)).first->second;
}

std::optional<ParticipantKey> EnvelopeReader::SenderOf(dds_instance_handle_t publication) {
  const Sender* s = Remember(publication);
  if (s == nullptr) return std::nullopt;
  return s->participant;
}

std::optional<std::string> EnvelopeReader::PartitionOf(dds_instance_handle_t publication) {
  const Sender* s = Remember(publication);
  if (s == nullptr) return std::nullopt;
  return s->partition;
}

}  // namespace ramone::wire

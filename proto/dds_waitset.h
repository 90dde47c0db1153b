#pragma once

#include <cstdint>
#include <vector>

#include "dds/dds.h"
#include "proto/dds_participant.h"

namespace ramone::wire {

// A waitset with a guard condition for shutdown: Wait blocks until an attached
// condition triggers, Shutdown() is called (from any thread), or the timeout
// passes. No sleeping and polling. Throws DdsError on a failed call.
class Waitset {
 public:
  // The tag Wait reports for the guard condition.
  static constexpr dds_attach_t kShutdownTag = -1;

  explicit Waitset(const Participant& participant);
  ~Waitset();
  Waitset(const Waitset&) = delete;
  Waitset& operator=(const Waitset&) = delete;

  // Attaches a condition (e.g. EnvelopeReader::condition()) reported as `tag` (>= 0).
  void Attach(dds_entity_t condition, dds_attach_t tag);
  // Tags of the triggered conditions, kShutdownTag among them once Shutdown() was
  // called; empty when `timeout` (ns, DDS_INFINITY allowed) passed first.
  std::vector<dds_attach_t> Wait(dds_duration_t timeout);
  // Triggers the guard condition; it stays triggered. Thread-safe.
  void Shutdown();
  bool shutdown_requested() const;

 private:
  dds_entity_t waitset_;
  dds_entity_t guard_;
  size_t attached_ = 1;
};

}  // namespace ramone::wire

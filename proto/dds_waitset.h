#pragma once

#include <cstdint>
#include <vector>

#include "dds/dds.h"
#include "proto/dds_participant.h"

namespace ramone::wire {

// A DDS guard condition: a flag that any thread may raise to wake a Waitset it is attached to.
// It stays triggered until Take() resets it. Deleted with the object (or with its participant).
// Thread-safe. Throws DdsError on a failed call.
class GuardCondition {
 public:
  explicit GuardCondition(const Participant& participant);
  ~GuardCondition();
  GuardCondition(const GuardCondition&) = delete;
  GuardCondition& operator=(const GuardCondition&) = delete;

  dds_entity_t handle() const { return guard_; }
  // Raises the flag (dds_set_guardcondition).
  void Trigger();
  // Whether the flag is raised, leaving it so (dds_read_guardcondition).
  bool triggered() const;
  // Whether the flag was raised, and lowers it (dds_take_guardcondition).
  bool Take();

 private:
  dds_entity_t guard_;
};

// A waitset with a guard condition for shutdown: Wait blocks until an attached
// condition triggers, Shutdown() is called (from any thread), or the timeout
// passes. No sleeping and polling. Throws DdsError on a failed call.
//
// What may be attached: a read condition (EnvelopeReader::condition(), triggered while samples
// wait), a GuardCondition (triggered until taken), or an entity whose status mask is set
// (EnvelopeWriter::matched_condition(), triggered while a status change is unread).
class Waitset {
 public:
  // The tag Wait reports for the guard condition.
  static constexpr dds_attach_t kShutdownTag = -1;

  explicit Waitset(const Participant& participant);
  ~Waitset();
  Waitset(const Waitset&) = delete;
  Waitset& operator=(const Waitset&) = delete;

  // Attaches a condition reported as `tag` (>= 0); one condition at most once.
  void Attach(dds_entity_t condition, dds_attach_t tag);
  // Detaches an attached condition; detach an entity before deleting it.
  void Detach(dds_entity_t condition);
  size_t attached() const { return attached_; }
  // Tags of the triggered conditions, kShutdownTag among them once Shutdown() was
  // called; empty when `timeout` (ns, DDS_INFINITY allowed) passed first.
  std::vector<dds_attach_t> Wait(dds_duration_t timeout);
  // Triggers the guard condition; it stays triggered. Thread-safe.
  void Shutdown();
  bool shutdown_requested() const;

 private:
  dds_entity_t waitset_;
  GuardCondition shutdown_;
  size_t attached_ = 1;
};

}  // namespace ramone::wire

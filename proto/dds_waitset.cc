#include "proto/dds_waitset.h"

#include <stdexcept>

#include "proto/dds_check.h"

namespace ramone::wire {

Waitset::Waitset(const Participant& participant)
    : waitset_(Check(dds_create_waitset(participant.handle()), "dds_create_waitset")),
      guard_(Check(dds_create_guardcondition(participant.handle()), "dds_create_guardcondition")) {
  Check(dds_waitset_attach(waitset_, guard_, kShutdownTag), "dds_waitset_attach(guard)");
}

Waitset::~Waitset() {
  dds_delete(waitset_);
  dds_delete(guard_);
}

void Waitset::Attach(dds_entity_t condition, dds_attach_t tag) {
  if (tag < 0) throw std::invalid_argument("Waitset::Attach: tag must be >= 0");
  Check(dds_waitset_attach(waitset_, condition, tag), "dds_waitset_attach");
  ++attached_;
}

std::vector<dds_attach_t> Waitset::Wait(dds_duration_t timeout) {
  std::vector<dds_attach_t> tags(attached_);
  const int32_t n =
      Check(dds_waitset_wait(waitset_, tags.data(), tags.size(), timeout), "dds_waitset_wait");
  tags.resize(static_cast<size_t>(n));
  return tags;
}

void Waitset::Shutdown() { Check(dds_set_guardcondition(guard_, true), "dds_set_guardcondition"); }

bool Waitset::shutdown_requested() const {
  bool triggered = false;
  Check(dds_read_guardcondition(guard_, &triggered), "dds_read_guardcondition");
  return triggered;
}

}  // namespace ramone::wire

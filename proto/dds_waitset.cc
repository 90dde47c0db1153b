#include "proto/dds_waitset.h"

#include <algorithm>
#include <stdexcept>

#include "proto/dds_check.h"

namespace ramone::wire {

GuardCondition::GuardCondition(const Participant& participant)
    : guard_(Check(dds_create_guardcondition(participant.handle()), "dds_create_guardcondition")) {}

GuardCondition::~GuardCondition() { dds_delete(guard_); }

void GuardCondition::Trigger() {
  Check(dds_set_guardcondition(guard_, true), "dds_set_guardcondition");
}

bool GuardCondition::triggered() const {
  bool triggered = false;
  Check(dds_read_guardcondition(guard_, &triggered), "dds_read_guardcondition");
  return triggered;
}

bool GuardCondition::Take() {
  bool triggered = false;
  Check(dds_take_guardcondition(guard_, &triggered), "dds_take_guardcondition");
  return triggered;
}

Waitset::Waitset(const Participant& participant)
    : waitset_(Check(dds_create_waitset(participant.handle()), "dds_create_waitset")),
      shutdown_(participant) {
  Check(dds_waitset_attach(waitset_, shutdown_.handle(), kShutdownTag),
        "dds_waitset_attach(guard)");
}

Waitset::~Waitset() { dds_delete(waitset_); }

void Waitset::Attach(dds_entity_t condition, dds_attach_t tag) {
  if (tag < 0) throw std::invalid_argument("Waitset::Attach: tag must be >= 0");
  Check(dds_waitset_attach(waitset_, condition, tag), "dds_waitset_attach");
  ++attached_;
}

void Waitset::Detach(dds_entity_t condition) {
  Check(dds_waitset_detach(waitset_, condition), "dds_waitset_detach");
  --attached_;
}

std::vector<dds_attach_t> Waitset::Wait(dds_duration_t timeout) {
  std::vector<dds_attach_t> tags(attached_);
  const int32_t n =
      Check(dds_waitset_wait(waitset_, tags.data(), tags.size(), timeout), "dds_waitset_wait");
  // More may have triggered than there are slots (never, while attached_ is exact).
  tags.resize(std::min(static_cast<size_t>(n), tags.size()));
  return tags;
}

void Waitset::Shutdown() { shutdown_.Trigger(); }

bool Waitset::shutdown_requested() const { return shutdown_.triggered(); }

}  // namespace ramone::wire

#include "coordinator/worker_binding.h"

namespace ramone::coordinator {

WorkerBindings::Verdict WorkerBindings::OnStatus(
    const std::string& id, const std::optional<wire::ParticipantKey>& sender, bool live,
    const std::function<bool(const wire::ParticipantKey&)>& confirms) {
  if (!sender.has_value()) return Verdict::kImpostor;
  auto it = bindings_.find(id);
  if (it == bindings_.end()) {
    bindings_.emplace(id, Binding{*sender, false});
    return Verdict::kBound;
  }
  Binding& b = it->second;
  if (b.participant == *sender) return Verdict::kSame;
  if (!live) {
    b = Binding{*sender, false};
    return Verdict::kRebound;
  }
  if (!b.confirmed && confirms && confirms(*sender)) {
    b = Binding{*sender, true};
    return Verdict::kRebound;
  }
  return Verdict::kImpostor;
}

bool WorkerBindings::Accepts(const std::string& id,
                             const std::optional<wire::ParticipantKey>& sender) const {
  if (!sender.has_value()) return false;
  auto it = bindings_.find(id);
  return it != bindings_.end() && it->second.participant == *sender;
}

void WorkerBindings::Confirm(const std::string& id) {
  auto it = bindings_.find(id);
  if (it != bindings_.end()) it->second.confirmed = true;
}

bool WorkerBindings::confirmed(const std::string& id) const {
  auto it = bindings_.find(id);
  return it != bindings_.end() && it->second.confirmed;
}

std::optional<wire::ParticipantKey> WorkerBindings::participant(const std::string& id) const {
  auto it = bindings_.find(id);
  if (it == bindings_.end()) return std::nullopt;
  return it->second.participant;
}

const char* VerdictName(WorkerBindings::Verdict v) {
  switch (v) {
    case WorkerBindings::Verdict::kBound:
      return "bound";
    case WorkerBindings::Verdict::kSame:
      return "same";
    case WorkerBindings::Verdict::kRebound:
      return "rebound";
    case WorkerBindings::Verdict::kImpostor:
      return "impostor";
  }
  return "?";
}

}  // namespace ramone::coordinator

#pragma once

#include <cstddef>
#include <functional>
#include <map>
#include <optional>
#include <string>

#include "proto/participant_key.h"

namespace ramone::coordinator {

// Which DDS participant speaks for each worker id.
//
// A worker id is only a string in the samples; anyone who can publish on the status and result
// topics can write any id into them. The coordinator therefore binds each id to the participant
// (its GUID, as DDS discovery established it: with DDS Security, the authenticated participant)
// whose status first announced it, and accepts statuses, departures and results under that id
// from that participant only. Everything else under the id is an impostor's and is dropped.
//
// Rebinding: a status from another participant takes the id over only
//   - when the worker is not live (lost or departed: a restarted worker has a new participant), or
//   - when the bound participant has not been confirmed and the new one is (confirmed: it owns
//     a reader of the id's task partition; under DDS Security only a holder of the id's
//     certificate may create one, so a participant that announced an id it is not certified
//     for cannot keep it from the one that is).
// Pure bookkeeping, no DDS calls: the evaluator passes in what DDS says.
class WorkerBindings {
 public:
  enum class Verdict {
    kBound,     // first announcement of the id: bound to the sender
    kSame,      // from the bound participant
    kRebound,   // taken over by the sender (see above)
    kImpostor,  // from another participant (or one DDS no longer knows): drop it
  };

  // A status sample for `id` from `sender`. `live`: whether the evaluator counts the worker as
  // live; `confirms(p)`: whether participant p owns a reader of the id's task partition.
  Verdict OnStatus(const std::string& id, const std::optional<wire::ParticipantKey>& sender,
                   bool live, const std::function<bool(const wire::ParticipantKey&)>& confirms);
  // Whether a result or departure under `id` from `sender` comes from the bound participant.
  bool Accepts(const std::string& id, const std::optional<wire::ParticipantKey>& sender) const;
  // Marks the id's bound participant as owning a reader of its task partition.
  void Confirm(const std::string& id);
  bool confirmed(const std::string& id) const;
  // The participant bound to the id, if any.
  std::optional<wire::ParticipantKey> participant(const std::string& id) const;
  // Forgets the id (a worker table that drops workers drops their binding with them).
  void Forget(const std::string& id) { bindings_.erase(id); }
  size_t size() const { return bindings_.size(); }

 private:
  struct Binding {
    wire::ParticipantKey participant{};
    bool confirmed = false;
  };
  std::map<std::string, Binding> bindings_;
};

const char* VerdictName(WorkerBindings::Verdict v);

}  // namespace ramone::coordinator

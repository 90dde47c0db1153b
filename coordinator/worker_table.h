#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "coordinator/worker_binding.h"
#include "proto/job.pb.h"
#include "proto/task.pb.h"

namespace ramone::coordinator {

// Whether a worker with this backend can evaluate this objective.
bool BackendServes(pb::BackendKind backend, pb::Objective objective);

// Whether a worker with this backend may take this task: a task carrying Task.sim_gate is a
// robot trial and goes only to BACKEND_ROBOT; any other episode only to BACKEND_SIM (a robot
// worker refuses tasks without a passed sim-gate); test functions to BACKEND_ANALYTIC.
bool TaskServedBy(pb::BackendKind backend, const pb::Task& task);

// Seconds as a steady-clock duration, capped at about 30 years (no overflow in time_point sums).
std::chrono::steady_clock::duration SteadySeconds(double s);

struct WorkerTableOptions {
  uint32_t max_workers = 2048;  // entries, live and gone
  double forget_after_s = 10;   // a gone worker's entry is forgotten this long after it went
  double worker_timeout_s = 2;  // a live worker silent this long is silent (Silent())
  uint32_t tasks_per_slot = 2;  // capacity: slots * this
  double max_backoff_s = 600;   // cap of the backoff after missed deadlines
  // Only workers whose backend serves it count as serving; OBJECTIVE_UNSPECIFIED: all do.
  pb::Objective objective = pb::OBJECTIVE_UNSPECIFIED;
};

// The coordinator's table of workers: who is live, who speaks for which id, who may take how
// many tasks now. Pure bookkeeping: no DDS calls; the caller passes in what DDS says (senders,
// whether a participant reads an id's tasks) and reads the time from the injected clock `now`.
//
// Admission (Admit): a new id costs the caller a task writer, so at most kJoinsPerWake new ids
// are admitted per wake-up (StartWake) in all and kJoinsPerParticipantPerWake from any one
// sending participant; further new ids are dropped and counted (deferred) and their next
// heartbeat tries again. A new id at a full table (max_workers) takes the place of the worker
// gone longest, else of the live but unconfirmed one heard from least recently (it holds no
// task); when every entry is a confirmed live worker it is dropped and counted (refused). An
// admitted id is bound to its sender (WorkerBindings), and a status under a bound id from
// another participant is an impostor's.
//
// Forgetting: a gone worker (Lose) is forgotten forget_after_s after it went (ForgetGone), or
// earlier to make room; forgetting drops its binding and calls `on_forget(id)` so that the
// caller frees the id's task writer. Forgotten entries are counted.
//
// Backoff: after a missed deadline of length T (OnMissed) a worker takes no task for
// T * 2^(misses - 1), at most max_backoff_s, then one task at a time until it answers
// (OnAnswer resets the misses). A worker that has not answered yet also takes one task at a
// time; a robot worker always takes one.
class WorkerTable {
 public:
  using Clock = std::chrono::steady_clock;
  using Now = std::function<Clock::time_point()>;

  // New ids admitted per wake-up, in all and from one sending participant: each costs the
  // caller a task writer (about a millisecond of DDS work), and unbounded, a flood of new ids
  // from one process would hold a wake-up for seconds and outnumber real workers' admissions.
  static constexpr uint32_t kJoinsPerWake = 32;
  static constexpr uint32_t kJoinsPerParticipantPerWake = 8;

  struct Worker {
    pb::WorkerStatus status;  // its last heartbeat
    Clock::time_point last_seen{};
    bool alive = false;
    uint32_t in_flight = 0;             // tasks it holds
    uint64_t answered = 0;              // results accepted from it
    uint32_t misses = 0;                // deadlines missed since its last answer
    Clock::time_point backoff_until{};  // after a miss: no new task before this
    Clock::time_point gone_since{};     // when it died or left (alive == false)
    // Answered, and has not missed a deadline since.
    bool proven() const { return answered > 0 && misses == 0; }
  };

  struct Counts {
    uint64_t workers_lost = 0;  // workers declared dead or that left (Lose)
    uint64_t forgotten = 0;     // entries dropped
    uint64_t refused = 0;       // new ids dropped because the table was full
    uint64_t deferred = 0;      // new ids dropped past a wake-up's admissions
  };

  enum class Admission {
    kDeferred,  // a new id past this wake-up's admissions: dropped (counted)
    kRefused,   // a new id at a table full of confirmed live workers: dropped (counted)
    kImpostor,  // from a participant the id is not bound to: dropped (the caller counts it)
    kAccepted,  // from the bound participant, or a new id now bound to its sender
    kRebound,   // the id was taken over by the sender: what the previous one held is lost
  };

  // A live worker offered a task: its id, its entry, and how many ids its participant speaks
  // for among the live workers (1 for a worker process; more for fakes from one process).
  struct Candidate {
    const std::string* id;
    Worker* worker;
    int64_t sharing;
  };

  WorkerTable(const WorkerTableOptions& options, Now now,
              std::function<void(const std::string& id)> on_forget);

  // Starts a wake-up's admission quotas.
  void StartWake();
  // A valid status of `id` from `sender`. `reads_tasks(p)`: whether participant p owns a reader
  // of the id's task partition (false for an id the caller has no task writer for). A new id
  // that is accepted gets a gone entry: the caller gives it a task writer, then calls Heard.
  Admission Admit(const std::string& id, const std::optional<wire::ParticipantKey>& sender,
                  const std::function<bool(const wire::ParticipantKey&)>& reads_tasks);
  // A heartbeat of an admitted id (std::out_of_range for another): a gone entry joins (live, no
  // misses, nothing answered or held), and the status and the time it was seen are kept.
  void Heard(const std::string& id, pb::WorkerStatus status);
  // Confirms the live workers whose bound participant reads their task partition
  // (`reads_tasks(id, p)`); only confirmed workers count as live and take tasks.
  void ConfirmReaders(
      const std::function<bool(const std::string&, const wire::ParticipantKey&)>& reads_tasks);
  // Whether a departure or result under `id` from `sender` comes from the bound participant.
  bool Speaks(const std::string& id, const std::optional<wire::ParticipantKey>& sender) const {
    return bindings_.Accepts(id, sender);
  }

  // The worker is gone (dead, left, taken over): holds nothing, forgotten later. The id must be
  // in the table (std::out_of_range).
  void Lose(const std::string& id);
  // Live workers whose last heartbeat is older than worker_timeout_s.
  std::vector<std::string> Silent() const;
  // Forgets the entries gone longer than forget_after_s.
  void ForgetGone();
  // Drops the entry and its binding (see the class comment).
  void Forget(const std::string& id);

  // A result accepted from the worker: no more backoff, and a sign of life.
  void OnAnswer(const std::string& id);
  // The worker missed, at `now`, a deadline of `timeout_s`: its task is returned and it is backed
  // off from `now`. Returns the backoff in seconds (0 for an id not in the table).
  double OnMissed(const std::string& id, double timeout_s, Clock::time_point now);
  // An assignment of the worker's ended without a miss (answered elsewhere, or not needed).
  void Release(const std::string& id);
  // Tasks `w` may take at `now` besides those in flight (backoff, probation, capacity); 0 for a
  // worker that is not live and confirmed or whose backend does not serve the task.
  int64_t FreeCapacity(const std::string& id, const Worker& w, const pb::Task& task,
                       Clock::time_point now) const;
  // The live workers in id order (Candidate).
  std::vector<Candidate> LiveWorkers();

  // The earliest time at which the table changes by itself: a live worker's silence, a gone
  // one's forget time and, when `tasks_wait`, a backoff's end; max() if none.
  Clock::time_point NextEvent(bool tasks_wait) const;

  const Worker* find(const std::string& id) const;
  bool live(const std::string& id) const;
  uint32_t live_workers() const;     // live and confirmed
  uint32_t serving_workers() const;  // ... whose backend serves options.objective
  uint32_t robot_workers() const;    // ... robot workers
  // The live workers by backend ("2 BACKEND_ANALYTIC, 1 BACKEND_SIM", or "none").
  std::string LiveBackends() const;
  size_t size() const { return workers_.size(); }
  const Counts& counts() const { return counts_; }

 private:
  bool Serves(const Worker& w) const;
  // Admission's quota for a new id from `sender` in this wake-up (counts a deferral).
  bool TakeJoin(const std::string& id, const std::optional<wire::ParticipantKey>& sender);
  bool MakeRoom(const std::string& id);  // for a new id; false when full of confirmed workers

  WorkerTableOptions options_;
  Now now_;
  std::function<void(const std::string&)> on_forget_;
  std::map<std::string, Worker> workers_;
  // worker id -> the participant that speaks for it; an id erased from workers_ is forgotten
  // here too, so that the bindings stay as bounded as the table.
  WorkerBindings bindings_;
  Counts counts_;
  uint64_t joins_ = 0;
  uint32_t joins_this_wake_ = 0;
  std::map<wire::ParticipantKey, uint32_t> joins_by_participant_;  // this wake-up's admissions
};

}  // namespace ramone::coordinator

#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "coordinator/evaluator.h"
#include "coordinator/worker_binding.h"
#include "proto/dds_channel.h"
#include "proto/dds_participant.h"
#include "proto/dds_waitset.h"
#include "proto/job.pb.h"
#include "proto/task.pb.h"

namespace ramone::coordinator {

// Worker ids one DDS writer may speak for in the coordinator's status and result readers.
inline constexpr uint32_t kIdsPerWriter = 4;

struct DdsEvaluatorOptions {
  uint32_t domain_id = 0;
  std::string job_id = "sweep";    // partitions "ramone/<job>" and "ramone/<job>/<worker>"
  uint32_t min_workers = 1;        // the first batch waits until this many workers are live
  double startup_timeout_s = 120;  // ... for at most this long, then throws
  double task_timeout_s = 30;      // an assignment not answered within this is made again
  // The same for a robot task (one carrying Task.sim_gate): a trial with the operator's
  // confirmation and the robot's reset takes minutes, not the seconds of a simulated episode.
  double robot_task_timeout_s = 900;
  double worker_timeout_s = 2;  // a worker silent (no heartbeat) this long is dead
  uint32_t tasks_per_slot = 2;  // in flight per worker: slots * this (queued at the worker)
  // A task held by this many distinct workers without an answer throws (the same worker holding
  // it again does not count); so does one assigned 4 * max_attempts times in all.
  uint32_t max_attempts = 8;
  // The job's objective: only workers whose backend serves it count as serving (min_workers, and
  // the wait when none is live). OBJECTIVE_UNSPECIFIED: every worker counts.
  pb::Objective objective = pb::OBJECTIVE_UNSPECIFIED;
  // The worker table: live workers and recently gone ones, at most max_workers entries. A gone
  // worker's entry and task writer are freed forget_after_s after it went; when the table is full
  // of live workers, statuses of new ids are dropped and counted (refused). At most
  // wire::kMaxReaderInstances / 2.
  uint32_t max_workers = 2048;
  double forget_after_s = 10;
  // After a missed deadline a worker gets no task for the missed deadline's length
  // (task_timeout_s, or robot_task_timeout_s for a robot task) * 2^(misses - 1), at most this,
  // then one probe task at a time until it answers.
  double max_backoff_s = 600;
  // While workers are awaited or a batch waits: a "dds: waiting ..." / "dds: batch ..." line
  // this often.
  double wait_log_s = 5;
  // Called at every wake-up (there is no periodic one: call Waker() to wake the evaluator for
  // it); may throw to end the run (the coordinator uses it, woken by WorkerSpawner::OnExit, to
  // notice that all of its spawned workers exited).
  std::function<void()> watchdog;
};

// Counts of everything unusual the evaluator saw; all are logged as they happen.
struct DdsEvaluatorStats {
  uint64_t results = 0;       // results accepted (one per task)
  uint64_t malformed = 0;     // bodies that do not parse, or envelope and body disagree
  uint64_t unknown = 0;       // results for tasks that were never assigned (to that worker)
  uint64_t duplicates = 0;    // late or repeated results of tasks already answered
  uint64_t foreign = 0;       // samples naming another job (in this job's partition)
  uint64_t reassigned = 0;    // assignments made again (worker died, hung, or deadline)
  uint64_t workers_lost = 0;  // workers declared dead or that left
  uint64_t forgotten = 0;     // gone workers whose entry and writer were freed
  uint64_t refused = 0;       // statuses of new worker ids dropped because the table was full
  uint64_t deferred = 0;      // statuses of new ids dropped past a wake-up's admissions
  uint64_t missed = 0;        // deadlines missed
  uint64_t impostors = 0;     // samples under a worker id from a participant not bound to it
  uint64_t aborted = 0;       // results of aborted robot trials (assigned again, never scored)
  // Statuses and results of writers that wrote more worker ids than kIdsPerWriter, dropped before
  // the readers stored them (a flood of fresh ids from one writer; wire::WriterQuota).
  uint64_t over_quota = 0;
};

// Evaluator over DDS: farms tasks out to ramone-worker processes of the same job
// and domain (ramone/proto/dds_*.h for the wire).
//
// Assignment: a worker is live once its heartbeats come from the participant its id is bound
// to and that participant owns the matched reader of its task partition (see below); it is
// usable when it is live, its heartbeats are fresh (worker_timeout_s),
// its backend can evaluate the task (TaskServedBy: a robot task, one carrying a sim-gate
// record, only on a robot worker, one at a time and under robot_task_timeout_s; any other
// episode only on a sim worker; analytic for test functions) and the worker's task reader is
// matched to the writer of its partition (so nothing is sent before it can be received). Each task
// goes to the usable worker with the most free capacity (slots * tasks_per_slot minus tasks in
// flight) under a fresh wire task id and a deadline of task_timeout_s. Workers that have answered
// come first: a worker that has not answered yet (or is probed after a backoff) holds one task at a
// time, and while a worker that answered is live such a task is only a speculative copy: it stays
// pending for the answered workers and the first result wins, so a worker that never answers delays
// nothing. A task that already missed a deadline or lost its worker goes only to workers that have
// answered while any is live. An assignment is made again when its worker dies (disposed status, or
// no heartbeat for worker_timeout_s: killed or stopped processes) or its deadline passes; a worker
// that missed a deadline is backed off (max_backoff_s) and then probed with one task until it
// answers again. The first result for a task wins; every later one is a duplicate and dropped.
// Results are returned in task order with the caller's task ids, so the outcome is independent of
// how many workers took part and of the order results arrived in.
//
// Who speaks for a worker id: each id is bound to the DDS participant whose status
// announced it (WorkerBindings: rebinding, confirmation); statuses, departures and
// results under the id from any other participant are impostors', counted and
// dropped. A worker gets tasks only once its bound participant owns the matched
// reader of its task partition, and its results are accepted only from a writer in
// its own partition ("ramone/<job>/<worker>"; the result reader subscribes to
// "ramone/<job>/*" and checks each writer's partition). With DDS Security
// (deploy/cyclonedds/secure.xml) and one certificate per worker (scripts/make-certs)
// only the holder of an id's certificate may read or write that partition, so results
// under an id are accepted only from a participant certified for it.
//
// The worker table holds at most max_workers ids. A gone worker is forgotten (entry, task
// writer and binding) forget_after_s after it went; a new id arriving at a full table takes
// the place of the worker gone longest, else of the live but unconfirmed one heard from least
// recently (it holds no task); when every entry is a confirmed live worker the new id's status
// is dropped and counted (refused). So a flood of fake ids costs bounded memory and writers.
// Before any of that, the status and result readers let each DDS writer create at most
// kIdsPerWriter worker ids in them (a worker writes under its one id); a writer's samples under
// further ids are dropped by Cyclone before it keeps an instance for them, so a flood of fresh
// ids from one writer costs a constant per sample and never wakes the evaluator (counted:
// over quota). The readers' instance limits (wire::kMaxReaderInstances) bound the rest.
// Ids are admitted (given a task writer) at most 32 per wake-up and 8 per sending participant;
// the statuses of further new ids are dropped and counted (deferred) and their next heartbeat
// tries again, so that a flood from one process cannot crowd out other workers' admissions and
// never holds a wake-up long enough to starve the heartbeats and results of workers in the
// table. A result from a worker's bound participant refreshes its liveness like a heartbeat.
//
// Progress: a line "dds: progress: <Summary()>" at most once a second after a batch,
// and at once when the number of live workers changes.
//
// Waiting: event driven, no polling period. Each wait on the waitset ends at the earliest
// pending time computed from the state (a task deadline, a worker's liveness expiry, a gone
// worker's forget time, a backoff end while tasks wait, the next progress line, the startup or
// no-worker limit), or without a timeout when nothing is pending, or earlier when a condition
// triggers: worker statuses (data, disposal, lost liveliness), results (during a batch), a
// reader matching or unmatching a worker's task writer (publication-matched status), Waker()
// and RequestStop(). wakeups() counts the returns from the waitset.
//
// Never fatal: malformed bodies, unknown tasks, duplicates, other jobs' samples and a
// flood of worker ids are counted (stats()) and logged (rate-limited). Throws
// std::runtime_error when min_workers serving workers do not come within
// startup_timeout_s, when no serving worker is live for startup_timeout_s during a
// batch (both say which backends are live), when a task reaches max_attempts, or when
// RequestStop() was called; DdsError when DDS fails; std::invalid_argument for
// bad options.
class DdsEvaluator final : public Evaluator {
 public:
  explicit DdsEvaluator(const DdsEvaluatorOptions& options);
  ~DdsEvaluator() override;
  DdsEvaluator(const DdsEvaluator&) = delete;
  DdsEvaluator& operator=(const DdsEvaluator&) = delete;

  std::vector<pb::Result> EvaluateBatch(const std::vector<pb::Task>& tasks) override;

  // Blocks until `n` serving workers are live, throwing after `timeout_s`.
  void WaitForWorkers(uint32_t n, double timeout_s);
  // Makes a running or later EvaluateBatch throw. Thread-safe.
  void RequestStop() { waitset_.Shutdown(); }
  // A callable that wakes a waiting evaluator at once, so that it calls options.watchdog
  // (e.g. from WorkerSpawner::OnExit when a spawned worker exits). Thread-safe; it may outlive
  // the evaluator, and then does nothing.
  std::function<void()> Waker();
  // Returns from the waitset so far (each wait that ended, by a condition or a timeout); the
  // final counts line ends with it. Thread-safe.
  uint64_t wakeups() const { return wakeups_.load(); }

  uint32_t live_workers() const;
  // Live workers whose backend serves options.objective.
  uint32_t serving_workers() const;
  // The live workers by backend ("2 BACKEND_ANALYTIC, 1 BACKEND_SIM", or "none").
  std::string LiveBackends() const;
  size_t table_size() const { return workers_.size(); }
  const DdsEvaluatorStats& stats() const { return stats_; }
  // One line for the progress log: live workers and every non-zero count.
  std::string Summary() const;

 private:
  using Clock = std::chrono::steady_clock;

  struct Worker {
    pb::WorkerStatus status;
    Clock::time_point last_seen;
    bool alive = false;
    uint32_t in_flight = 0;
    uint64_t answered = 0;                        // results accepted from it
    uint32_t misses = 0;                          // deadlines missed since its last answer
    Clock::time_point backoff_until{};            // after a miss: no new task before this
    Clock::time_point gone_since{};               // when it died or left (alive == false)
    std::unique_ptr<wire::EnvelopeWriter> tasks;  // freed when the entry is forgotten
    dds_attach_t tag = 0;  // of tasks' matched condition in the waitset; 0: not attached
  };
  // Shared with the Waker()s: the wake guard, or null once the evaluator is gone.
  struct WakeTarget {
    std::mutex mutex;
    wire::GuardCondition* guard = nullptr;
  };
  struct Attempt {
    size_t index = 0;
    std::string worker_id;
    Clock::time_point deadline;
    bool live = true;      // false once answered, given up (re-assigned) or its worker died
    double timeout_s = 0;  // the deadline's length: task_timeout_s, or robot_task_timeout_s
    uint32_t attempt = 0;  // Task.attempt as sent
  };
  struct Batch {
    const std::vector<pb::Task>* tasks = nullptr;
    std::vector<std::optional<pb::Result>> results;
    std::vector<uint32_t> attempts;                 // per task
    std::vector<std::vector<std::string>> holders;  // per task: distinct workers that held it
    std::vector<bool> retried;                      // per task: missed a deadline or lost a worker
    std::vector<bool> speculative;  // per task: a copy is out with a worker that has not answered
    std::vector<size_t> pending;    // task indices waiting for a worker, in order
    size_t done = 0;
  };

  // Waits until a condition triggers, the earliest pending time or `until` (whichever comes
  // first), then takes what arrived and expires what is due.
  void Poll(Batch* batch, Clock::time_point until);
  // The earliest time at which the state changes by itself: a live attempt's deadline (in a
  // batch), a worker's liveness expiry or forget time, a backoff end (while tasks wait); max()
  // if none.
  Clock::time_point NextEvent(const Batch* batch) const;
  size_t HandleStatus(Batch* batch);  // returns the samples taken
  void HandleResults(Batch* batch);
  void ExpireWorkers(Batch* batch);
  void ExpireDeadlines(Batch* batch);
  void Dispatch(Batch* batch);
  void LoseWorker(const std::string& id, const char* why, Batch* batch);
  void Requeue(Attempt* attempt, Batch* batch);
  // The worker table.
  bool MakeRoom(const std::string& id);  // for a new id; false when full of confirmed workers
  void Forget(const std::string& id);    // drops the entry, its task writer and its binding
  void ForgetGone();                     // forgets entries gone longer than forget_after_s
  bool Serves(const Worker& w) const;
  // Tasks `w` may take now besides those in flight (backoff, probation, capacity).
  int64_t FreeCapacity(const std::string& id, const Worker& w, const pb::Task& task,
                       Clock::time_point now) const;
  // Live confirmed robot workers.
  uint32_t robot_workers() const;
  void ConfirmReaders();
  void CountImpostor(const char* what, const std::string& id,
                     const char* why = "from a participant not bound to it");
  void CountOverQuota();  // stats_.over_quota from the readers, logged as it grows

  DdsEvaluatorOptions options_;
  wire::Participant participant_;
  wire::EnvelopeReader status_;
  wire::EnvelopeReader results_;
  wire::GuardCondition wake_;  // Waker(); outlives the waitset it is attached to
  wire::Waitset waitset_;
  std::shared_ptr<WakeTarget> wake_target_;
  std::atomic<uint64_t> wakeups_{0};
  std::unordered_map<dds_attach_t, std::string> writer_tags_;  // waitset tag -> worker id
  dds_attach_t next_writer_tag_;
  std::map<std::string, Worker> workers_;
  // worker id -> the participant that speaks for it; an id erased from workers_ is Forget()-ten
  // here too, so that the bindings stay as bounded as the table.
  WorkerBindings bindings_;
  std::unordered_map<uint64_t, Attempt> attempts_;  // wire task id -> attempt, this batch
  uint64_t session_base_ = 0;                       // wire ids of this process: base + n
  uint64_t next_wire_id_ = 0;
  uint64_t batch_first_wire_id_ = 0;
  DdsEvaluatorStats stats_;
  bool waited_for_workers_ = false;
  Clock::time_point last_progress_log_{};
  uint32_t logged_live_ = 0;
  uint64_t joins_ = 0;
  uint32_t joins_this_wake_ = 0;  // task writers created in this wake-up (bounded)
  std::map<wire::ParticipantKey, uint32_t> joins_by_participant_;  // this wake-up's admissions
};

// Whether a worker with this backend can evaluate this objective.
bool BackendServes(pb::BackendKind backend, pb::Objective objective);

// Whether a worker with this backend may take this task: a task carrying Task.sim_gate is a
// robot trial and goes only to BACKEND_ROBOT; any other episode only to BACKEND_SIM (a robot
// worker refuses tasks without a passed sim-gate); test functions to BACKEND_ANALYTIC.
bool TaskServedBy(pb::BackendKind backend, const pb::Task& task);

}  // namespace ramone::coordinator

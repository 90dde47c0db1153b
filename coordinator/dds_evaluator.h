#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "coordinator/evaluator.h"
#include "coordinator/scheduler.h"
#include "coordinator/worker_table.h"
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

// Counts of everything unusual the evaluator saw; all are logged as they happen. The worker
// table and the scheduler keep theirs (WorkerTable::Counts, Scheduler::Counts), the DDS shell the
// rest.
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
// Structure: a thin DDS shell around two pure units. WorkerTable (coordinator/worker_table.h)
// decides admission, identity, forgetting and backoff; Scheduler (coordinator/scheduler.h)
// decides which task goes to which worker, speculation, retries and the batch's results. The
// shell takes the samples, checks what only DDS knows (parse, job, sender, partition), keeps
// a task writer per worker in the table, sends what the scheduler assigns and waits.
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

  uint32_t live_workers() const { return table_.live_workers(); }
  // Live workers whose backend serves options.objective.
  uint32_t serving_workers() const { return table_.serving_workers(); }
  // The live workers by backend ("2 BACKEND_ANALYTIC, 1 BACKEND_SIM", or "none").
  std::string LiveBackends() const { return table_.LiveBackends(); }
  size_t table_size() const { return table_.size(); }
  DdsEvaluatorStats stats() const;
  // One line for the progress log: live workers and every non-zero count.
  std::string Summary() const;

 private:
  using Clock = std::chrono::steady_clock;
  // The task writers, one per worker in the table, each attached to the waitset; the
  // scheduler's TaskSink.
  class TaskWriters;
  // Shared with the Waker()s: the wake guard, or null once the evaluator is gone.
  struct WakeTarget {
    std::mutex mutex;
    wire::GuardCondition* guard = nullptr;
  };

  // Dispatches and waits until every task of the batch (n tasks, robot trials among them or
  // not) has a result.
  void RunBatch(size_t n, bool robot_batch);
  // Waits until a condition triggers, the earliest pending time or `until` (whichever comes
  // first), then takes what arrived and expires what is due.
  void Poll(Clock::time_point until);
  size_t HandleStatus();  // returns the samples taken
  void OnDeparture(const wire::Received<pb::WorkerStatus>& r);
  bool ValidStatus(const wire::Received<pb::WorkerStatus>& r);
  void OnStatus(wire::Received<pb::WorkerStatus>* r);
  void HandleResults();
  bool ValidResult(const wire::Received<pb::Result>& r);
  void CountImpostor(const char* what, const std::string& id,
                     const char* why = "from a participant not bound to it");
  void CountOverQuota();  // over_quota_ from the readers, logged as it grows

  DdsEvaluatorOptions options_;
  wire::Participant participant_;
  wire::EnvelopeReader status_;
  wire::EnvelopeReader results_;
  wire::GuardCondition wake_;  // Waker(); outlives the waitset it is attached to
  wire::Waitset waitset_;
  std::shared_ptr<WakeTarget> wake_target_;
  std::atomic<uint64_t> wakeups_{0};
  std::unique_ptr<TaskWriters> writers_;  // before the table, which frees its writers
  WorkerTable table_;
  Scheduler scheduler_;
  // The shell's counts (DdsEvaluatorStats).
  uint64_t malformed_ = 0;
  uint64_t foreign_ = 0;
  uint64_t impostors_ = 0;
  uint64_t over_quota_ = 0;
  bool waited_for_workers_ = false;
  Clock::time_point last_progress_log_{};
  uint32_t logged_live_ = 0;
};

// BackendServes and TaskServedBy: coordinator/worker_table.h.

}  // namespace ramone::coordinator

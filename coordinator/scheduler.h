#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "coordinator/evaluator.h"
#include "coordinator/worker_table.h"
#include "proto/task.pb.h"

namespace ramone::coordinator {

// Where the scheduler's assignments go: the evaluator's DDS task writers, a fake in tests.
class TaskSink {
 public:
  virtual ~TaskSink() = default;
  // Whether a task sent to the worker now would be delivered (its task reader is matched).
  virtual bool Reachable(const std::string& worker_id) = 0;
  // Sends `task` (Task.task_id the wire id, Task.worker_id the worker); false when sending
  // failed (the sink logs why): the scheduler then loses the worker.
  virtual bool Send(const pb::Task& task) = 0;
};

struct SchedulerOptions {
  std::string job_id = "sweep";       // written into every task sent
  double task_timeout_s = 30;         // an assignment's deadline
  double robot_task_timeout_s = 900;  // ... of a robot task (one carrying Task.sim_gate)
  // A task held by this many distinct workers without an answer throws (the same worker holding
  // it again does not count); so does one assigned 4 * max_attempts times in all.
  uint32_t max_attempts = 8;
};

// Which task of a batch goes to which worker of a WorkerTable, and what comes of the answers.
// Pure: no DDS calls; tasks go out through a TaskSink, time comes from the injected clock.
//
// Assignment (Dispatch): each waiting task goes, in task order, to the worker with the best
// key (proven: answered, and no miss since; fresh: no miss since its last answer and never held
// this task; its participant speaks for fewer ids; most free capacity:
// WorkerTable::FreeCapacity), the first in id order among equals, under a fresh wire task id
// (session_base + n) and a deadline of task_timeout_s (robot_task_timeout_s for a robot task).
// While a proven worker that serves the task is live, a task given to a worker that is not
// proven is only a speculative copy: the task stays waiting for the proven workers, and the
// first result wins. A task that missed a deadline, lost its worker or has a copy out waits for
// a proven worker while one is live.
//
// Retry: an assignment whose worker is lost (LoseWorker) or whose deadline passes
// (ExpireDeadlines: counted missed, the worker backed off) waits again, counted reassigned,
// unless another live assignment of the task is still out. An aborted robot trial's result is
// not kept and the task waits again. Dispatch throws std::runtime_error when a task held by
// max_attempts distinct workers would go to another one, or when it was assigned
// 4 * max_attempts times.
//
// Results (Expects, Accept): the first result for a task is kept under the caller's task id;
// a later one is a duplicate, as is a late one of an earlier batch of this session; a result
// for a wire id never assigned to its worker is unknown. FinishBatch returns the results in
// task order.
class Scheduler {
 public:
  using Clock = WorkerTable::Clock;

  struct Counts {
    uint64_t results = 0;     // results kept (one per task)
    uint64_t unknown = 0;     // results for tasks never assigned (to that worker)
    uint64_t duplicates = 0;  // late or repeated results of tasks already answered
    uint64_t reassigned = 0;  // assignments made again
    uint64_t missed = 0;      // deadlines missed
    uint64_t aborted = 0;     // results of aborted robot trials (assigned again)
  };

  // `table` outlives the scheduler; wire ids are session_base + 1, + 2, ...
  Scheduler(const SchedulerOptions& options, WorkerTable* table, WorkerTable::Now now,
            uint64_t session_base);

  // Starts a batch: every task waits for a worker. `tasks` outlives the batch.
  void StartBatch(const std::vector<pb::Task>& tasks);
  // Ends a batch whose tasks all have results: frees the capacity of copies still out and
  // returns the results in task order.
  std::vector<pb::Result> FinishBatch();
  // Ends a batch that was given up (an exception): its assignments are left as they are.
  void AbandonBatch() { batch_.reset(); }
  bool in_batch() const { return batch_.has_value(); }
  size_t done() const { return batch_ ? batch_->done : 0; }
  size_t waiting() const { return batch_ ? batch_->pending.size() : 0; }

  // Assigns what waits to the workers that may take it (see the class comment).
  void Dispatch(TaskSink* sink);

  // Whether a result under `wire_id` from `worker_id` is for an assignment of this batch made
  // to that worker; else it is counted (duplicate of an earlier batch, or unknown) and logged.
  bool Expects(uint64_t wire_id, const std::string& worker_id);
  // A result Expects() took, from the worker's bound participant and partition; `hook` sees it
  // (with its task and attempt) before it is kept.
  void Accept(pb::Result result, const Evaluator::ResultHook& hook);

  // The worker is gone: its live assignments wait again (in a batch).
  void LoseWorker(const std::string& id, const char* why);
  // Loses the silent workers and forgets the long-gone ones.
  void ExpireWorkers();
  // Assignments past their deadline wait again; their workers are backed off.
  void ExpireDeadlines();
  // The earliest time at which the state changes by itself: a live assignment's deadline (in a
  // batch) and WorkerTable::NextEvent; max() if none.
  Clock::time_point NextEvent() const;

  const Counts& counts() const { return counts_; }

 private:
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
    std::vector<bool> speculative;  // per task: a copy is out with a worker that is not proven
    std::vector<size_t> pending;    // task indices waiting for a worker, in order
    size_t done = 0;
  };
  // The best worker for task i among `live` at `now`, with whether it is proven; none: null.
  struct Pick {
    const WorkerTable::Candidate* worker = nullptr;
    bool proven = false;
  };
  Pick Choose(size_t i, const std::vector<WorkerTable::Candidate>& live, bool proven_live,
              TaskSink* sink, Clock::time_point now);
  // Sends task i to `to`; false when the send failed (the worker is lost).
  bool Assign(size_t i, const WorkerTable::Candidate& to, TaskSink* sink);
  // Task i waits again, unless it has a result, a live assignment, or already waits.
  void Requeue(size_t i);

  SchedulerOptions options_;
  WorkerTable* table_;
  WorkerTable::Now now_;
  std::optional<Batch> batch_;
  std::unordered_map<uint64_t, Attempt> attempts_;  // wire task id -> attempt, this batch
  uint64_t session_base_;
  uint64_t next_wire_id_;
  uint64_t batch_first_wire_id_;
  Counts counts_;
};

}  // namespace ramone::coordinator

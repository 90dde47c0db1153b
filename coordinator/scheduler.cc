#include "coordinator/scheduler.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <map>
#include <stdexcept>
#include <tuple>
#include <utility>

namespace ramone::coordinator {

namespace {

// Whether a worker among `live` that answered and never missed since serves `task`.
bool AnyProven(const std::vector<WorkerTable::Candidate>& live, const pb::Task& task) {
  return std::any_of(live.begin(), live.end(), [&task](const WorkerTable::Candidate& c) {
    return c.worker->proven() && TaskServedBy(c.worker->status.backend(), task);
  });
}

}  // namespace

Scheduler::Scheduler(const SchedulerOptions& options, WorkerTable* table, WorkerTable::Now now,
                     uint64_t session_base)
    : options_(options),
      table_(table),
      now_(std::move(now)),
      session_base_(session_base),
      next_wire_id_(session_base + 1),
      batch_first_wire_id_(next_wire_id_) {}

void Scheduler::StartBatch(const std::vector<pb::Task>& tasks) {
  Batch b;
  b.tasks = &tasks;
  b.results.resize(tasks.size());
  b.attempts.assign(tasks.size(), 0);
  b.holders.resize(tasks.size());
  b.retried.assign(tasks.size(), false);
  b.speculative.assign(tasks.size(), false);
  for (size_t i = 0; i < tasks.size(); ++i) b.pending.push_back(i);
  batch_ = std::move(b);
  attempts_.clear();
  batch_first_wire_id_ = next_wire_id_;
}

std::vector<pb::Result> Scheduler::FinishBatch() {
  // Whatever is still assigned is no longer needed: free the workers' capacity.
  for (auto& [wire_id, a] : attempts_) {
    if (!a.live) continue;
    a.live = false;
    table_->Release(a.worker_id);
  }
  std::vector<pb::Result> out;
  out.reserve(batch_->results.size());
  for (auto& r : batch_->results) out.push_back(std::move(*r));
  batch_.reset();
  return out;
}

void Scheduler::Dispatch(TaskSink* sink) {
  Batch& b = *batch_;
  if (b.pending.empty()) return;
  // Work on a copy: a failed send re-queues into b.pending.
  const std::vector<size_t> todo = std::move(b.pending);
  b.pending.clear();
  std::vector<size_t> left;
  // Live workers, checked once per round; whether any proven one is live, per objective and
  // kind (robot task or not).
  const auto now = now_();
  const std::vector<WorkerTable::Candidate> live = table_->LiveWorkers();
  std::map<std::pair<pb::Objective, bool>, bool> proven_by_kind;
  for (size_t i : todo) {
    if (b.results[i].has_value()) continue;  // a speculative copy answered it
    const pb::Task& task = (*b.tasks)[i];
    const std::pair<pb::Objective, bool> kind{task.objective(), task.has_sim_gate()};
    auto proven = proven_by_kind.find(kind);
    if (proven == proven_by_kind.end()) {
      proven = proven_by_kind.emplace(kind, AnyProven(live, task)).first;
    }
    const bool proven_live = proven->second;
    const Pick pick = Choose(i, live, proven_live, sink, now);
    if (pick.worker == nullptr || !Assign(i, *pick.worker, sink)) {
      left.push_back(i);
      continue;
    }
    if (!pick.proven && proven_live) {
      // A worker that is not proven gets a copy; the task stays pending for the proven
      // workers, so one that never answers delays nothing.
      b.speculative[i] = true;
      left.push_back(i);
    }
  }
  left.insert(left.end(), b.pending.begin(), b.pending.end());
  std::sort(left.begin(), left.end());
  left.erase(std::unique(left.begin(), left.end()), left.end());
  b.pending = std::move(left);
}

Scheduler::Pick Scheduler::Choose(size_t i, const std::vector<WorkerTable::Candidate>& live,
                                  bool proven_live, TaskSink* sink, Clock::time_point now) {
  const Batch& b = *batch_;
  const pb::Task& task = (*b.tasks)[i];
  // Proven workers first; then those that never missed and did not hold this task; then those
  // whose participant speaks for fewer ids; then the most free capacity. A task that already
  // missed a deadline, lost its worker or has a speculative copy out waits for a proven one,
  // while any is live.
  const bool proven_only = (b.retried[i] || b.speculative[i]) && proven_live;
  const std::vector<std::string>& held_by = b.holders[i];
  Pick best;
  std::tuple<bool, bool, int64_t, int64_t> best_key{false, false, 0, 0};
  for (const WorkerTable::Candidate& c : live) {
    const bool proven = c.worker->proven();
    if (proven_only && !proven) continue;
    const int64_t free = table_->FreeCapacity(*c.id, *c.worker, task, now);
    if (free <= 0 || !sink->Reachable(*c.id)) continue;
    const bool fresh =
        c.worker->misses == 0 && std::find(held_by.begin(), held_by.end(), *c.id) == held_by.end();
    const std::tuple<bool, bool, int64_t, int64_t> key{proven, fresh, -c.sharing, free};
    if (best.worker == nullptr || key > best_key) {
      best = Pick{&c, proven};
      best_key = key;
    }
  }
  return best;
}

bool Scheduler::Assign(size_t i, const WorkerTable::Candidate& to, TaskSink* sink) {
  Batch& b = *batch_;
  const pb::Task& task = (*b.tasks)[i];
  const std::string& id = *to.id;
  std::vector<std::string>& holders = b.holders[i];
  const bool new_holder = std::find(holders.begin(), holders.end(), id) == holders.end();
  if ((new_holder && holders.size() >= options_.max_attempts) ||
      b.attempts[i] >= 4 * options_.max_attempts) {
    throw std::runtime_error(
        fmt::format("dds: task {} assigned {} times to {} distinct workers without an answer",
                    task.task_id(), b.attempts[i], holders.size()));
  }
  const uint64_t wire_id = next_wire_id_++;
  pb::Task out = task;
  out.set_task_id(wire_id);
  out.set_job_id(options_.job_id);
  out.set_worker_id(id);
  out.set_attempt(b.attempts[i]);
  if (!sink->Send(out)) {
    LoseWorker(id, "send failed");
    return false;
  }
  ++b.attempts[i];
  if (new_holder) holders.push_back(id);
  ++to.worker->in_flight;
  const bool robot_task = task.has_sim_gate();
  const double timeout_s = robot_task ? options_.robot_task_timeout_s : options_.task_timeout_s;
  attempts_[wire_id] = Attempt{i,
                               id,
                               now_() + std::chrono::duration_cast<Clock::duration>(
                                            std::chrono::duration<double>(timeout_s)),
                               true,
                               timeout_s,
                               out.attempt()};
  return true;
}

bool Scheduler::Expects(uint64_t wire_id, const std::string& worker_id) {
  auto it = attempts_.find(wire_id);
  if (it != attempts_.end() && it->second.worker_id == worker_id) return true;
  const bool earlier_batch = wire_id > session_base_ && wire_id < batch_first_wire_id_ &&
                             (wire_id >> 40) == (session_base_ >> 40);
  if (earlier_batch) {
    ++counts_.duplicates;
    spdlog::info("dds: late result of an earlier batch (task {} from {}) dropped", wire_id,
                 worker_id);
  } else {
    ++counts_.unknown;
    spdlog::warn("dds: result for unknown task {} from '{}' dropped (unknown {})", wire_id,
                 worker_id, counts_.unknown);
  }
  return false;
}

void Scheduler::Accept(pb::Result result, const Evaluator::ResultHook& hook) {
  Batch& b = *batch_;
  Attempt& a = attempts_.at(result.task_id());
  table_->OnAnswer(result.worker_id());  // it answers: no more backoff
  if (a.live) {
    a.live = false;
    table_->Release(a.worker_id);
  }
  if (b.results[a.index].has_value()) {
    ++counts_.duplicates;
    spdlog::info("dds: duplicate result of task {} from {} dropped", result.task_id(),
                 result.worker_id());
    return;
  }
  const pb::Task& task = (*b.tasks)[a.index];
  if (result.episode().aborted()) {
    // A robot trial that was aborted has no cost: assign the task again (up to max_attempts,
    // after which the job stops as for an unanswered task).
    ++counts_.aborted;
    spdlog::warn("dds: task {} aborted on {} ({}), assigning it again", result.task_id(),
                 result.worker_id(), result.episode().abort_reason());
    result.set_task_id(task.task_id());
    if (hook) hook(task, a.attempt, &result);
    Requeue(a.index);
    return;
  }
  result.set_task_id(task.task_id());
  if (hook) hook(task, a.attempt, &result);
  b.results[a.index] = std::move(result);
  ++b.done;
  ++counts_.results;
}

void Scheduler::LoseWorker(const std::string& id, const char* why) {
  table_->Lose(id);
  size_t requeued = 0;
  for (auto& [wire_id, a] : attempts_) {
    if (a.live && a.worker_id == id) {
      a.live = false;
      if (batch_) {
        batch_->retried[a.index] = true;
        Requeue(a.index);
        ++requeued;
      }
    }
  }
  // Workers that never answered (a flood of fake ids) are lost quietly after the first 64.
  const uint64_t lost = table_->counts().workers_lost;
  if (table_->find(id)->answered > 0 || requeued > 0 || lost <= 64 || lost % 1000 == 0) {
    spdlog::warn("dds: worker {} lost ({}), {} task(s) assigned again; {} live (lost {})", id, why,
                 requeued, table_->live_workers(), lost);
  }
}

void Scheduler::Requeue(size_t i) {
  Batch& b = *batch_;
  if (b.results[i].has_value()) return;
  // Another live attempt of the same task is still running: let it finish.
  for (const auto& [wire_id, a] : attempts_) {
    if (a.live && a.index == i) return;
  }
  if (std::find(b.pending.begin(), b.pending.end(), i) != b.pending.end()) return;
  b.pending.insert(std::upper_bound(b.pending.begin(), b.pending.end(), i), i);
  ++counts_.reassigned;
}

void Scheduler::ExpireWorkers() {
  for (const std::string& id : table_->Silent()) LoseWorker(id, "silent");
  table_->ForgetGone();
}

void Scheduler::ExpireDeadlines() {
  Batch& b = *batch_;
  const auto now = now_();
  for (auto& [wire_id, a] : attempts_) {
    if (!a.live || a.deadline > now) continue;
    a.live = false;
    if (b.results[a.index].has_value()) {
      // Answered by another worker (a speculative copy): no miss, only the capacity back.
      table_->Release(a.worker_id);
      continue;
    }
    ++counts_.missed;
    b.retried[a.index] = true;
    const double backoff = table_->OnMissed(a.worker_id, a.timeout_s, now);
    if (counts_.missed <= 64 || counts_.missed % 1000 == 0) {
      spdlog::warn(
          "dds: task {} not answered by {} within {} s, assigning it again; {} backed off {} s "
          "(missed {})",
          wire_id, a.worker_id, a.timeout_s, a.worker_id, backoff, counts_.missed);
    }
    Requeue(a.index);
  }
}

Scheduler::Clock::time_point Scheduler::NextEvent() const {
  auto next = Clock::time_point::max();
  // Deadlines are expired during a batch only (a batch that threw may leave some live).
  if (batch_) {
    for (const auto& [wire_id, a] : attempts_) {
      if (a.live) next = std::min(next, a.deadline);
    }
  }
  return std::min(next, table_->NextEvent(batch_ && !batch_->pending.empty()));
}

}  // namespace ramone::coordinator

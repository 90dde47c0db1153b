#include "coordinator/dds_evaluator.h"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <sstream>
#include <stdexcept>

namespace ramone::coordinator {

namespace {

constexpr dds_attach_t kStatusTag = 1;
constexpr dds_attach_t kResultsTag = 2;
constexpr auto kPollPeriod = std::chrono::milliseconds(100);
constexpr auto kWaitLogPeriod = std::chrono::seconds(5);

// Wire ids carry a per-process tag in the top 24 bits, so that a result meant
// for an earlier coordinator process is never taken for one of ours.
uint64_t SessionBase() {
  const auto now = std::chrono::system_clock::now().time_since_epoch().count();
  uint64_t tag =
      (static_cast<uint64_t>(getpid()) * 0x9E3779B97F4A7C15ull) ^ static_cast<uint64_t>(now);
  tag = (tag ^ (tag >> 29)) & 0xFFFFFFull;
  if (tag == 0) tag = 1;
  return tag << 40;
}

}  // namespace

bool BackendServes(pb::BackendKind backend, pb::Objective objective) {
  switch (objective) {
    case pb::OBJECTIVE_EPISODE:
      return backend == pb::BACKEND_SIM || backend == pb::BACKEND_ROBOT;
    case pb::OBJECTIVE_SPHERE:
    case pb::OBJECTIVE_ELLIPSOID:
    case pb::OBJECTIVE_ROSENBROCK:
    case pb::OBJECTIVE_RASTRIGIN:
      return backend == pb::BACKEND_ANALYTIC;
    default:
      return false;
  }
}

DdsEvaluator::DdsEvaluator(const DdsEvaluatorOptions& options)
    : options_(options),
      participant_(options.domain_id),
      status_(participant_, wire::Channel::kWorkerStatus, wire::JobPartition(options.job_id)),
      results_(participant_, wire::Channel::kResult, wire::JobPartition(options.job_id)),
      waitset_(participant_),
      session_base_(SessionBase()),
      next_wire_id_(session_base_ + 1),
      batch_first_wire_id_(next_wire_id_) {
  if (options_.task_timeout_s <= 0) throw std::invalid_argument("task_timeout_s: must be > 0");
  if (options_.worker_timeout_s <= 0) throw std::invalid_argument("worker_timeout_s: must be > 0");
  if (options_.tasks_per_slot < 1) throw std::invalid_argument("tasks_per_slot: must be >= 1");
  if (options_.max_attempts < 1) throw std::invalid_argument("max_attempts: must be >= 1");
  waitset_.Attach(status_.condition(), kStatusTag);
  waitset_.Attach(results_.condition(), kResultsTag);
  spdlog::info("dds: job {} on domain {}, waiting for workers", options_.job_id,
               options_.domain_id);
}

DdsEvaluator::~DdsEvaluator() { spdlog::info("dds: final counts: {}", Summary()); }

uint32_t DdsEvaluator::live_workers() const {
  uint32_t n = 0;
  for (const auto& [id, w] : workers_) n += w.alive && bindings_.confirmed(id) ? 1 : 0;
  return n;
}

std::string DdsEvaluator::Summary() const {
  std::ostringstream s;
  s << "live workers " << live_workers();
  const std::pair<const char*, uint64_t> counts[] = {
      {"results", stats_.results},    {"malformed", stats_.malformed},
      {"unknown", stats_.unknown},    {"duplicates", stats_.duplicates},
      {"foreign", stats_.foreign},    {"reassigned", stats_.reassigned},
      {"aborted", stats_.aborted},    {"workers lost", stats_.workers_lost},
      {"impostors", stats_.impostors}};
  for (const auto& [name, n] : counts) s << ", " << name << " " << n;
  return s.str();
}

void DdsEvaluator::WaitForWorkers(uint32_t n, double timeout_s) {
  const auto start = Clock::now();
  auto next_log = start + kWaitLogPeriod;
  while (live_workers() < n) {
    if (waitset_.shutdown_requested()) throw std::runtime_error("dds: stopped");
    if (Clock::now() - start > std::chrono::duration<double>(timeout_s)) {
      throw std::runtime_error("dds: only " + std::to_string(live_workers()) + " of " +
                               std::to_string(n) + " workers of job " + options_.job_id +
                               " on domain " + std::to_string(options_.domain_id) + " after " +
                               std::to_string(timeout_s) + " s");
    }
    if (Clock::now() >= next_log) {
      spdlog::info("dds: waiting for workers: {} of {} live", live_workers(), n);
      next_log += kWaitLogPeriod;
    }
    Poll(nullptr);
  }
  spdlog::info("dds: {} worker(s) live", live_workers());
}

std::vector<pb::Result> DdsEvaluator::EvaluateBatch(const std::vector<pb::Task>& tasks) {
  if (!waited_for_workers_) {
    WaitForWorkers(options_.min_workers, options_.startup_timeout_s);
    waited_for_workers_ = true;
  }
  Batch batch;
  batch.tasks = &tasks;
  batch.results.resize(tasks.size());
  batch.attempts.assign(tasks.size(), 0);
  for (size_t i = 0; i < tasks.size(); ++i) batch.pending.push_back(i);
  attempts_.clear();
  batch_first_wire_id_ = next_wire_id_;

  auto next_log = Clock::now() + kWaitLogPeriod;
  while (batch.done < tasks.size()) {
    if (waitset_.shutdown_requested()) throw std::runtime_error("dds: stopped");
    Dispatch(&batch);
    Poll(&batch);
    if (Clock::now() >= next_log) {
      spdlog::info("dds: batch {}/{} done, {} waiting for a worker; {}", batch.done, tasks.size(),
                   batch.pending.size(), Summary());
      next_log = Clock::now() + kWaitLogPeriod;
    }
  }
  // Whatever is still assigned is no longer needed: free the workers' capacity.
  for (auto& [id, a] : attempts_) {
    if (!a.live) continue;
    a.live = false;
    auto it = workers_.find(a.worker_id);
    if (it != workers_.end() && it->second.in_flight > 0) --it->second.in_flight;
  }
  const uint32_t live = live_workers();
  if (live != logged_live_ || Clock::now() - last_progress_log_ > std::chrono::seconds(1)) {
    spdlog::info("dds: progress: {}", Summary());
    last_progress_log_ = Clock::now();
    logged_live_ = live;
  }
  std::vector<pb::Result> out;
  out.reserve(tasks.size());
  for (auto& r : batch.results) out.push_back(std::move(*r));
  return out;
}

void DdsEvaluator::Poll(Batch* batch) {
  // Sleep until a sample arrives, the next deadline passes, or a poll period ends.
  auto wake = Clock::now() + kPollPeriod;
  for (const auto& [id, a] : attempts_) {
    if (a.live) wake = std::min(wake, a.deadline);
  }
  const auto wait = std::max(wake - Clock::now(), Clock::duration::zero());
  waitset_.Wait(std::chrono::duration_cast<std::chrono::nanoseconds>(wait).count());
  if (options_.watchdog) options_.watchdog();
  HandleStatus(batch);
  if (batch != nullptr) HandleResults(batch);
  ConfirmReaders();
  ExpireWorkers(batch);
  if (batch != nullptr) ExpireDeadlines(batch);
}

void DdsEvaluator::CountImpostor(const char* what, const std::string& id) {
  ++stats_.impostors;
  // Every one of the first ten, then every hundredth: an impostor may flood.
  if (stats_.impostors <= 10 || stats_.impostors % 100 == 0) {
    spdlog::warn(
        "dds: {} under worker id '{}' from a participant not bound to it dropped "
        "(impostors {})",
        what, id, stats_.impostors);
  }
}

void DdsEvaluator::HandleStatus(Batch* batch) {
  for (auto& r : status_.Take<pb::WorkerStatus>()) {
    if (!r.has_data) {
      // The worker disposed its status (clean exit) or its writer is gone (lease expired).
      auto it = workers_.find(r.worker_id);
      if (it == workers_.end() || !it->second.alive) continue;
      if (!bindings_.Accepts(r.worker_id, status_.SenderOf(r.publication))) {
        CountImpostor("departure", r.worker_id);
        continue;
      }
      LoseWorker(r.worker_id, "left", batch);
      continue;
    }
    if (!r.parsed || r.body.worker_id() != r.worker_id) {
      ++stats_.malformed;
      spdlog::warn("dds: malformed worker status from '{}' dropped (malformed {})", r.worker_id,
                   stats_.malformed);
      continue;
    }
    if (r.job_id != options_.job_id || r.body.job_id() != options_.job_id) {
      ++stats_.foreign;
      spdlog::warn("dds: status of worker '{}' of job '{}' ignored (foreign {})", r.worker_id,
                   r.body.job_id(), stats_.foreign);
      continue;
    }
    try {
      wire::ValidateId(r.worker_id, "worker id");
    } catch (const std::invalid_argument& e) {
      ++stats_.malformed;
      spdlog::warn("dds: worker status with a bad worker id dropped: {}", e.what());
      continue;
    }
    auto known = workers_.find(r.worker_id);
    const bool live = known != workers_.end() && known->second.alive;
    const auto verdict = bindings_.OnStatus(r.worker_id, status_.SenderOf(r.publication), live,
                                            [&known, this](const wire::ParticipantKey& p) {
                                              return known != workers_.end() &&
                                                     known->second.tasks &&
                                                     known->second.tasks->HasMatchedReaderOf(p);
                                            });
    if (verdict == WorkerBindings::Verdict::kImpostor) {
      CountImpostor("status", r.worker_id);
      continue;
    }
    if (verdict == WorkerBindings::Verdict::kRebound) {
      spdlog::warn("dds: worker id {} taken over by another participant", r.worker_id);
      // What the previous participant held is assigned again; the id joins anew below.
      if (live) LoseWorker(r.worker_id, "taken over", batch);
    }
    Worker& w = workers_[r.worker_id];
    if (!w.alive) {
      if (!w.tasks) {
        w.tasks = std::make_unique<wire::EnvelopeWriter>(
            participant_, wire::Channel::kTask,
            wire::WorkerPartition(options_.job_id, r.worker_id));
      }
      spdlog::info("dds: worker {} joined ({} on {}, pid {}, {} slot(s), version {})", r.worker_id,
                   pb::BackendKind_Name(r.body.backend()), r.body.host(), r.body.pid(),
                   r.body.slots(), r.body.version());
      w.alive = true;
      w.stalled = false;
      w.in_flight = 0;
    }
    w.status = std::move(r.body);
    w.last_seen = Clock::now();
  }
}

void DdsEvaluator::HandleResults(Batch* batch) {
  for (auto& r : results_.Take<pb::Result>()) {
    if (!r.has_data) continue;  // a worker's result writer went away
    if (!r.parsed || r.body.task_id() != r.task_id || r.body.worker_id() != r.worker_id) {
      ++stats_.malformed;
      spdlog::warn("dds: malformed result from '{}' (task {}) dropped (malformed {})", r.worker_id,
                   r.task_id, stats_.malformed);
      continue;
    }
    if (r.job_id != options_.job_id || r.body.job_id() != options_.job_id) {
      ++stats_.foreign;
      spdlog::warn("dds: result of job '{}' from '{}' ignored (foreign {})", r.body.job_id(),
                   r.worker_id, stats_.foreign);
      continue;
    }
    auto it = attempts_.find(r.task_id);
    if (it == attempts_.end() || it->second.worker_id != r.worker_id) {
      const bool earlier_batch = r.task_id > session_base_ && r.task_id < batch_first_wire_id_ &&
                                 (r.task_id >> 40) == (session_base_ >> 40);
      if (earlier_batch) {
        ++stats_.duplicates;
        spdlog::info("dds: late result of an earlier batch (task {} from {}) dropped", r.task_id,
                     r.worker_id);
      } else {
        ++stats_.unknown;
        spdlog::warn("dds: result for unknown task {} from '{}' dropped (unknown {})", r.task_id,
                     r.worker_id, stats_.unknown);
      }
      continue;
    }
    if (!bindings_.Accepts(r.worker_id, results_.SenderOf(r.publication))) {
      CountImpostor("result", r.worker_id);
      continue;
    }
    Attempt& a = it->second;
    auto sender = workers_.find(r.worker_id);
    if (sender != workers_.end()) sender->second.stalled = false;
    if (a.live) {
      a.live = false;
      auto wit = workers_.find(a.worker_id);
      if (wit != workers_.end() && wit->second.in_flight > 0) --wit->second.in_flight;
    }
    if (batch->results[a.index].has_value()) {
      ++stats_.duplicates;
      spdlog::info("dds: duplicate result of task {} from {} dropped", r.task_id, r.worker_id);
      continue;
    }
    if (r.body.aborted()) {
      // A robot trial that was aborted has no cost: assign the task again (up to
      // max_attempts, after which the job stops as for an unanswered task).
      ++stats_.aborted;
      spdlog::warn("dds: task {} aborted on {} ({}), assigning it again", r.task_id, r.worker_id,
                   r.body.episode().abort_reason());
      Requeue(&a, batch);
      continue;
    }
    pb::Result result = std::move(r.body);
    result.set_task_id((*batch->tasks)[a.index].task_id());
    batch->results[a.index] = std::move(result);
    ++batch->done;
    ++stats_.results;
  }
}

void DdsEvaluator::ExpireWorkers(Batch* batch) {
  const auto now = Clock::now();
  const auto timeout = std::chrono::duration<double>(options_.worker_timeout_s);
  std::vector<std::string> dead;
  for (const auto& [id, w] : workers_) {
    if (w.alive && now - w.last_seen > timeout) dead.push_back(id);
  }
  for (const auto& id : dead) LoseWorker(id, "silent", batch);
}

void DdsEvaluator::LoseWorker(const std::string& id, const char* why, Batch* batch) {
  Worker& w = workers_.at(id);
  w.alive = false;
  w.in_flight = 0;
  ++stats_.workers_lost;
  size_t requeued = 0;
  for (auto& [wire_id, a] : attempts_) {
    if (a.live && a.worker_id == id) {
      a.live = false;
      if (batch != nullptr) {
        Requeue(&a, batch);
        ++requeued;
      }
    }
  }
  spdlog::warn("dds: worker {} lost ({}), {} task(s) assigned again; {} live", id, why, requeued,
               live_workers());
}

void DdsEvaluator::Requeue(Attempt* attempt, Batch* batch) {
  const size_t i = attempt->index;
  if (batch->results[i].has_value()) return;
  // Another live attempt of the same task is still running: let it finish.
  for (const auto& [wire_id, a] : attempts_) {
    if (a.live && a.index == i) return;
  }
  if (std::find(batch->pending.begin(), batch->pending.end(), i) != batch->pending.end()) return;
  batch->pending.insert(std::upper_bound(batch->pending.begin(), batch->pending.end(), i), i);
  ++stats_.reassigned;
}

void DdsEvaluator::ExpireDeadlines(Batch* batch) {
  const auto now = Clock::now();
  for (auto& [wire_id, a] : attempts_) {
    if (!a.live || a.deadline > now) continue;
    spdlog::warn("dds: task {} not answered by {} within {} s, assigning it again", wire_id,
                 a.worker_id, options_.task_timeout_s);
    a.live = false;
    auto wit = workers_.find(a.worker_id);
    if (wit != workers_.end()) {
      if (wit->second.in_flight > 0) --wit->second.in_flight;
      wit->second.stalled = true;
    }
    Requeue(&a, batch);
  }
}

void DdsEvaluator::ConfirmReaders() {
  // A worker counts (live_workers) and gets tasks only once the matched reader of its task
  // partition is its bound participant's own: tasks go only to the participant whose results
  // are accepted.
  for (auto& [id, w] : workers_) {
    if (!w.alive || !w.tasks || bindings_.confirmed(id)) continue;
    const auto p = bindings_.participant(id);
    if (p.has_value() && w.tasks->HasMatchedReaderOf(*p)) {
      bindings_.Confirm(id);
      spdlog::info("dds: worker {} reads its tasks; {} live", id, live_workers());
    }
  }
}

bool DdsEvaluator::Usable(const std::string& id, Worker& w, pb::Objective objective) const {
  return w.alive && !w.stalled && BackendServes(w.status.backend(), objective) && w.tasks &&
         w.tasks->MatchedReaders() > 0 && bindings_.confirmed(id);
}

void DdsEvaluator::Dispatch(Batch* batch) {
  if (batch->pending.empty()) return;
  // Work on a copy: a failed send re-queues into batch->pending.
  const std::vector<size_t> todo = std::move(batch->pending);
  batch->pending.clear();
  std::vector<size_t> left;
  const auto deadline_after = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(options_.task_timeout_s));
  // Usable workers and their free capacity, checked once per round.
  std::vector<std::pair<Worker*, std::string>> usable;
  for (auto& [id, w] : workers_) {
    if (w.alive) usable.emplace_back(&w, id);
  }
  for (size_t i : todo) {
    const pb::Task& task = (*batch->tasks)[i];
    Worker* best = nullptr;
    const std::string* best_id = nullptr;
    int64_t best_free = 0;
    for (auto& [w, id] : usable) {
      if (!w->alive) continue;
      const int64_t free =
          static_cast<int64_t>(std::max<uint32_t>(w->status.slots(), 1)) * options_.tasks_per_slot -
          w->in_flight;
      if (free > best_free && Usable(id, *w, task.objective())) {
        best = w;
        best_id = &id;
        best_free = free;
      }
    }
    if (best == nullptr) {
      left.push_back(i);
      continue;
    }
    if (batch->attempts[i] >= options_.max_attempts) {
      throw std::runtime_error("dds: task " + std::to_string(task.task_id()) + " assigned " +
                               std::to_string(batch->attempts[i]) + " times without an answer");
    }
    const uint64_t wire_id = next_wire_id_++;
    pb::Task out = task;
    out.set_task_id(wire_id);
    out.set_job_id(options_.job_id);
    out.set_worker_id(*best_id);
    out.set_attempt(batch->attempts[i]);
    try {
      best->tasks->Send(*best_id, wire_id, options_.job_id, out);
    } catch (const std::exception& e) {
      spdlog::warn("dds: sending task {} to {} failed: {}", wire_id, *best_id, e.what());
      LoseWorker(*best_id, "send failed", batch);
      left.push_back(i);
      continue;
    }
    ++batch->attempts[i];
    ++best->in_flight;
    attempts_[wire_id] = Attempt{i, *best_id, Clock::now() + deadline_after, true};
  }
  left.insert(left.end(), batch->pending.begin(), batch->pending.end());
  std::sort(left.begin(), left.end());
  left.erase(std::unique(left.begin(), left.end()), left.end());
  batch->pending = std::move(left);
}

}  // namespace ramone::coordinator

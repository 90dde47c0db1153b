#include "coordinator/dds_evaluator.h"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <map>
#include <sstream>
#include <stdexcept>
#include <unordered_map>
#include <utility>

namespace ramone::coordinator {

namespace {

constexpr dds_attach_t kStatusTag = 1;
constexpr dds_attach_t kResultsTag = 2;
constexpr dds_attach_t kWakeTag = 3;
constexpr dds_attach_t kFirstWriterTag = 16;  // task writers' matched conditions: 16, 17, ...
// A timed wait lasts this much past the pending time, so that the strict comparisons against
// it (now - last_seen > timeout, ...) hold when it ends.
constexpr auto kWakeMargin = std::chrono::milliseconds(1);
constexpr uint32_t kTakeMax = 256;  // samples per take
// Status takes per wake-up at most (a flood is drained, parsing is cheap; the ids admitted per
// wake-up are bounded by the worker table).
constexpr int kStatusTakesPerWake = 256;

std::chrono::steady_clock::time_point SteadyNow() { return std::chrono::steady_clock::now(); }

WorkerTableOptions TableOptions(const DdsEvaluatorOptions& o) {
  WorkerTableOptions t;
  t.max_workers = o.max_workers;
  t.forget_after_s = o.forget_after_s;
  t.worker_timeout_s = o.worker_timeout_s;
  t.tasks_per_slot = o.tasks_per_slot;
  t.max_backoff_s = o.max_backoff_s;
  t.objective = o.objective;
  return t;
}

SchedulerOptions SchedulingOptions(const DdsEvaluatorOptions& o) {
  SchedulerOptions s;
  s.job_id = o.job_id;
  s.task_timeout_s = o.task_timeout_s;
  s.robot_task_timeout_s = o.robot_task_timeout_s;
  s.max_attempts = o.max_attempts;
  return s;
}

// Attaches a condition to a waitset for a scope.
class ScopedAttach {
 public:
  ScopedAttach(wire::Waitset* waitset, dds_entity_t condition, dds_attach_t tag)
      : waitset_(waitset), condition_(condition) {
    waitset_->Attach(condition_, tag);
  }
  ~ScopedAttach() {
    try {
      waitset_->Detach(condition_);
    } catch (const std::exception& e) {
      spdlog::warn("dds: {}", e.what());
    }
  }
  ScopedAttach(const ScopedAttach&) = delete;
  ScopedAttach& operator=(const ScopedAttach&) = delete;

 private:
  wire::Waitset* waitset_;
  dds_entity_t condition_;
};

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

class DdsEvaluator::TaskWriters final : public TaskSink {
 public:
  TaskWriters(const wire::Participant& participant, wire::Waitset* waitset, std::string job_id)
      : participant_(participant), waitset_(waitset), job_id_(std::move(job_id)) {}
  ~TaskWriters() override {
    for (auto& [id, w] : writers_) {
      try {
        waitset_->Detach(w.writer->matched_condition());
      } catch (const std::exception& e) {
        spdlog::warn("dds: {}", e.what());
      }
    }
  }
  TaskWriters(const TaskWriters&) = delete;
  TaskWriters& operator=(const TaskWriters&) = delete;

  bool Has(const std::string& id) const { return writers_.count(id) != 0; }
  // A writer on the id's task partition, whose reader's match wakes the waitset. Throws DdsError.
  void Open(const std::string& id) {
    auto writer = std::make_unique<wire::EnvelopeWriter>(participant_, wire::Channel::kTask,
                                                         wire::WorkerPartition(job_id_, id));
    waitset_->Attach(writer->matched_condition(), next_tag_);
    ids_[next_tag_] = id;
    writers_[id] = Writer{std::move(writer), next_tag_++};
  }
  void Close(const std::string& id) {
    auto it = writers_.find(id);
    if (it == writers_.end()) return;
    waitset_->Detach(it->second.writer->matched_condition());
    ids_.erase(it->second.tag);
    writers_.erase(it);
  }
  bool HasMatchedReaderOf(const std::string& id, const wire::ParticipantKey& p) const {
    auto it = writers_.find(id);
    return it != writers_.end() && it->second.writer->HasMatchedReaderOf(p);
  }
  // The writer's matched condition with this tag triggered: reset it.
  void TakeMatchedChange(dds_attach_t tag) {
    auto id = ids_.find(tag);
    if (id == ids_.end()) return;
    auto it = writers_.find(id->second);
    if (it != writers_.end()) it->second.writer->TakeMatchedChange();
  }

  bool Reachable(const std::string& id) override {
    auto it = writers_.find(id);
    return it != writers_.end() && it->second.writer->MatchedReaders() > 0;
  }
  bool Send(const pb::Task& task) override {
    try {
      writers_.at(task.worker_id())
          .writer->Send(task.worker_id(), task.task_id(), task.job_id(), task);
    } catch (const std::exception& e) {
      spdlog::warn("dds: sending task {} to {} failed: {}", task.task_id(), task.worker_id(),
                   e.what());
      return false;
    }
    return true;
  }

 private:
  struct Writer {
    std::unique_ptr<wire::EnvelopeWriter> writer;
    dds_attach_t tag = 0;  // of its matched condition in the waitset
  };
  const wire::Participant& participant_;
  wire::Waitset* waitset_;
  std::string job_id_;
  std::map<std::string, Writer> writers_;
  std::unordered_map<dds_attach_t, std::string> ids_;  // waitset tag -> worker id
  dds_attach_t next_tag_ = kFirstWriterTag;
};

DdsEvaluator::DdsEvaluator(const DdsEvaluatorOptions& options)
    : options_(options),
      participant_(options.domain_id),
      status_(participant_, wire::Channel::kWorkerStatus, wire::JobPartition(options.job_id),
              kIdsPerWriter),
      results_(participant_, wire::Channel::kResult, wire::WorkerPartitions(options.job_id),
               kIdsPerWriter),
      wake_(participant_),
      waitset_(participant_),
      wake_target_(std::make_shared<WakeTarget>()),
      writers_(std::make_unique<TaskWriters>(participant_, &waitset_, options.job_id)),
      table_(TableOptions(options), SteadyNow,
             [this](const std::string& id) { writers_->Close(id); }),
      scheduler_(SchedulingOptions(options), &table_, SteadyNow, SessionBase()) {
  if (options_.task_timeout_s <= 0) throw std::invalid_argument("task_timeout_s: must be > 0");
  if (options_.robot_task_timeout_s <= 0) {
    throw std::invalid_argument("robot_task_timeout_s: must be > 0");
  }
  if (options_.worker_timeout_s <= 0) throw std::invalid_argument("worker_timeout_s: must be > 0");
  if (options_.tasks_per_slot < 1) throw std::invalid_argument("tasks_per_slot: must be >= 1");
  if (options_.max_attempts < 1) throw std::invalid_argument("max_attempts: must be >= 1");
  if (options_.max_workers < 1 || options_.max_workers > wire::kMaxReaderInstances / 2) {
    throw std::invalid_argument("max_workers: must be in [1, " +
                                std::to_string(wire::kMaxReaderInstances / 2) + "]");
  }
  if (options_.wait_log_s <= 0) throw std::invalid_argument("wait_log_s: must be > 0");
  // Results are attached during a batch only: between batches they wait in the reader.
  waitset_.Attach(status_.condition(), kStatusTag);
  waitset_.Attach(wake_.handle(), kWakeTag);
  wake_target_->guard = &wake_;
  spdlog::info("dds: job {} on domain {}, waiting for workers", options_.job_id,
               options_.domain_id);
}

DdsEvaluator::~DdsEvaluator() {
  {
    std::lock_guard<std::mutex> lock(wake_target_->mutex);
    wake_target_->guard = nullptr;
  }
  spdlog::info("dds: final counts: {}, wakeups {}", Summary(), wakeups());
}

std::function<void()> DdsEvaluator::Waker() {
  return [target = wake_target_] {
    std::lock_guard<std::mutex> lock(target->mutex);
    if (target->guard != nullptr) target->guard->Trigger();
  };
}

DdsEvaluatorStats DdsEvaluator::stats() const {
  const WorkerTable::Counts& t = table_.counts();
  const Scheduler::Counts& s = scheduler_.counts();
  DdsEvaluatorStats out;
  out.results = s.results;
  out.malformed = malformed_;
  out.unknown = s.unknown;
  out.duplicates = s.duplicates;
  out.foreign = foreign_;
  out.reassigned = s.reassigned;
  out.workers_lost = t.workers_lost;
  out.forgotten = t.forgotten;
  out.refused = t.refused;
  out.deferred = t.deferred;
  out.missed = s.missed;
  out.impostors = impostors_;
  out.aborted = s.aborted;
  out.over_quota = over_quota_;
  return out;
}

std::string DdsEvaluator::Summary() const {
  const DdsEvaluatorStats st = stats();
  std::ostringstream s;
  s << "live workers " << live_workers();
  const std::pair<const char*, uint64_t> counts[] = {
      {"results", st.results},           {"malformed", st.malformed},
      {"unknown", st.unknown},           {"duplicates", st.duplicates},
      {"foreign", st.foreign},           {"reassigned", st.reassigned},
      {"aborted", st.aborted},           {"missed", st.missed},
      {"workers lost", st.workers_lost}, {"forgotten", st.forgotten},
      {"refused", st.refused},           {"deferred", st.deferred},
      {"impostors", st.impostors},       {"over quota", st.over_quota}};
  for (const auto& [name, n] : counts) s << ", " << name << " " << n;
  return s.str();
}

void DdsEvaluator::WaitForWorkers(uint32_t n, double timeout_s) {
  const auto start = Clock::now();
  const auto give_up = start + SteadySeconds(timeout_s);
  auto next_log = start + SteadySeconds(options_.wait_log_s);
  const std::string serving = options_.objective == pb::OBJECTIVE_UNSPECIFIED
                                  ? std::string()
                                  : " serving " + pb::Objective_Name(options_.objective);
  while (serving_workers() < n) {
    if (waitset_.shutdown_requested()) throw std::runtime_error("dds: stopped");
    if (Clock::now() - start > std::chrono::duration<double>(timeout_s)) {
      throw std::runtime_error(
          fmt::format("dds: only {} of {} workers{} of job {} on domain {} after {} s (live: {})",
                      serving_workers(), n, serving, options_.job_id, options_.domain_id, timeout_s,
                      LiveBackends()));
    }
    if (Clock::now() >= next_log) {
      spdlog::info("dds: waiting for workers{}: {} of {} live (live: {})", serving,
                   serving_workers(), n, LiveBackends());
      next_log += SteadySeconds(options_.wait_log_s);
    }
    Poll(std::min(give_up, next_log));
  }
  spdlog::info("dds: {} worker(s) live", live_workers());
}

std::vector<pb::Result> DdsEvaluator::EvaluateBatch(const std::vector<pb::Task>& tasks) {
  if (!waited_for_workers_) {
    WaitForWorkers(options_.min_workers, options_.startup_timeout_s);
    waited_for_workers_ = true;
  }
  const ScopedAttach results_attached(&waitset_, results_.condition(), kResultsTag);
  scheduler_.StartBatch(tasks);
  try {
    RunBatch(tasks.size(), std::any_of(tasks.begin(), tasks.end(),
                                       [](const pb::Task& t) { return t.has_sim_gate(); }));
  } catch (...) {
    scheduler_.AbandonBatch();
    throw;
  }
  std::vector<pb::Result> out = scheduler_.FinishBatch();
  const uint32_t live = live_workers();
  if (live != logged_live_ || Clock::now() - last_progress_log_ > std::chrono::seconds(1)) {
    spdlog::info("dds: progress: {}", Summary());
    last_progress_log_ = Clock::now();
    logged_live_ = live;
  }
  return out;
}

void DdsEvaluator::RunBatch(size_t n, bool robot_batch) {
  auto next_log = Clock::now() + SteadySeconds(options_.wait_log_s);
  auto served_at = Clock::now();  // the last time a serving worker was live
  auto robot_at = Clock::now();   // ... a robot worker, for a batch of robot tasks
  const auto no_server_limit = std::chrono::duration<double>(options_.startup_timeout_s);
  while (scheduler_.done() < n) {
    if (waitset_.shutdown_requested()) throw std::runtime_error("dds: stopped");
    if (serving_workers() > 0) {
      served_at = Clock::now();
    } else if (Clock::now() - served_at > no_server_limit) {
      throw std::runtime_error(fmt::format(
          "dds: no worker able to serve job {} for {} s with {} task(s) left (live: {})",
          options_.job_id, options_.startup_timeout_s, n - scheduler_.done(), LiveBackends()));
    }
    if (!robot_batch || table_.robot_workers() > 0) {
      robot_at = Clock::now();
    } else if (Clock::now() - robot_at > no_server_limit) {
      throw std::runtime_error(fmt::format(
          "dds: no robot worker for job {}'s robot trials for {} s with {} task(s) left (live: {})",
          options_.job_id, options_.startup_timeout_s, n - scheduler_.done(), LiveBackends()));
    }
    scheduler_.Dispatch(writers_.get());
    // Wake for the next log line, and for the no-worker limits while they run.
    auto until = next_log;
    if (serving_workers() == 0) {
      until = std::min(until, served_at + SteadySeconds(options_.startup_timeout_s));
    }
    if (robot_batch && table_.robot_workers() == 0) {
      until = std::min(until, robot_at + SteadySeconds(options_.startup_timeout_s));
    }
    Poll(until);
    if (Clock::now() >= next_log) {
      spdlog::info("dds: batch {}/{} done, {} waiting for a worker; {}", scheduler_.done(), n,
                   scheduler_.waiting(), Summary());
      next_log = Clock::now() + SteadySeconds(options_.wait_log_s);
    }
  }
}

void DdsEvaluator::Poll(Clock::time_point until) {
  // Wait for a condition, or until the earliest pending time; with none, without a timeout.
  const auto wake = std::min(until, scheduler_.NextEvent());
  dds_duration_t timeout = DDS_INFINITY;
  if (wake != Clock::time_point::max()) {
    const auto left = std::max(wake - Clock::now(), Clock::duration::zero()) + kWakeMargin;
    timeout = std::chrono::duration_cast<std::chrono::nanoseconds>(left).count();
  }
  const std::vector<dds_attach_t> triggered = waitset_.Wait(timeout);
  ++wakeups_;
  for (dds_attach_t tag : triggered) {
    if (tag == kWakeTag) {
      wake_.Take();
    } else if (tag >= kFirstWriterTag) {
      // A reader of a worker's task partition matched or unmatched: reset the trigger;
      // ConfirmReaders and Dispatch read the matches themselves.
      writers_->TakeMatchedChange(tag);
    }
  }
  if (options_.watchdog) options_.watchdog();
  CountOverQuota();
  // Drain a flood of statuses, so that real workers' heartbeats are not starved.
  table_.StartWake();
  for (int i = 0; i < kStatusTakesPerWake && HandleStatus() == kTakeMax; ++i) {
  }
  if (scheduler_.in_batch()) HandleResults();
  table_.ConfirmReaders([this](const std::string& id, const wire::ParticipantKey& p) {
    return writers_->HasMatchedReaderOf(id, p);
  });
  scheduler_.ExpireWorkers();
  if (scheduler_.in_batch()) scheduler_.ExpireDeadlines();
}

void DdsEvaluator::CountOverQuota() {
  const uint64_t before = over_quota_;
  over_quota_ = status_.refused() + results_.refused();
  // The first one, then one line per 100,000: a flood sends tens of thousands a second.
  const bool log = before == 0 || before / 100000 != over_quota_ / 100000;
  if (over_quota_ > before && log) {
    spdlog::warn(
        "dds: samples under more than {} worker ids from one writer dropped (over quota {})",
        kIdsPerWriter, over_quota_);
  }
}

void DdsEvaluator::CountImpostor(const char* what, const std::string& id, const char* why) {
  ++impostors_;
  // Every one of the first ten, then every hundredth: an impostor may flood.
  if (impostors_ <= 10 || impostors_ % 100 == 0) {
    spdlog::warn("dds: {} under worker id '{}' {} dropped (impostors {})", what, id, why,
                 impostors_);
  }
}

size_t DdsEvaluator::HandleStatus() {
  std::vector<wire::Received<pb::WorkerStatus>> samples = status_.Take<pb::WorkerStatus>(kTakeMax);
  for (auto& r : samples) {
    if (!r.has_data) {
      OnDeparture(r);
    } else if (ValidStatus(r)) {
      OnStatus(&r);
    }
  }
  return samples.size();
}

void DdsEvaluator::OnDeparture(const wire::Received<pb::WorkerStatus>& r) {
  // The worker disposed its status (clean exit) or its writer is gone (lease expired).
  if (!table_.live(r.worker_id)) return;
  if (!table_.Speaks(r.worker_id, status_.SenderOf(r.publication))) {
    CountImpostor("departure", r.worker_id);
    return;
  }
  scheduler_.LoseWorker(r.worker_id, "left");
}

bool DdsEvaluator::ValidStatus(const wire::Received<pb::WorkerStatus>& r) {
  if (!r.parsed || r.body.worker_id() != r.worker_id) {
    ++malformed_;
    spdlog::warn("dds: malformed worker status from '{}' dropped (malformed {})", r.worker_id,
                 malformed_);
    return false;
  }
  if (r.job_id != options_.job_id || r.body.job_id() != options_.job_id) {
    ++foreign_;
    spdlog::warn("dds: status of worker '{}' of job '{}' ignored (foreign {})", r.worker_id,
                 r.body.job_id(), foreign_);
    return false;
  }
  try {
    wire::ValidateId(r.worker_id, "worker id");
  } catch (const std::invalid_argument& e) {
    ++malformed_;
    spdlog::warn("dds: worker status with a bad worker id dropped: {}", e.what());
    return false;
  }
  return true;
}

void DdsEvaluator::OnStatus(wire::Received<pb::WorkerStatus>* r) {
  const std::string& id = r->worker_id;
  const auto admission = table_.Admit(
      id, status_.SenderOf(r->publication),
      [this, &id](const wire::ParticipantKey& p) { return writers_->HasMatchedReaderOf(id, p); });
  switch (admission) {
    case WorkerTable::Admission::kDeferred:
    case WorkerTable::Admission::kRefused:
      return;
    case WorkerTable::Admission::kImpostor:
      CountImpostor("status", id);
      return;
    case WorkerTable::Admission::kRebound:
      spdlog::warn("dds: worker id {} taken over by another participant", id);
      // What the previous participant held is assigned again; the id joins anew below.
      if (table_.live(id)) scheduler_.LoseWorker(id, "taken over");
      break;
    case WorkerTable::Admission::kAccepted:
      break;
  }
  if (!writers_->Has(id)) {
    try {
      writers_->Open(id);
    } catch (const std::exception& e) {
      // DDS out of resources for yet another writer: drop the status, never die.
      ++malformed_;
      spdlog::warn("dds: status of worker '{}' dropped: {}", id, e.what());
      table_.Forget(id);
      return;
    }
  }
  table_.Heard(id, std::move(r->body));
}

void DdsEvaluator::HandleResults() {
  const Evaluator::ResultHook hook = [this](const pb::Task& task, uint32_t attempt,
                                            pb::Result* result) {
    OnResult(task, attempt, result);
  };
  for (auto& r : results_.Take<pb::Result>()) {
    if (!r.has_data) continue;  // a worker's result writer went away
    if (!ValidResult(r) || !scheduler_.Expects(r.task_id, r.worker_id)) continue;
    if (!table_.Speaks(r.worker_id, results_.SenderOf(r.publication))) {
      CountImpostor("result", r.worker_id);
      continue;
    }
    // Written in the worker's own partition: under DDS Security only its certificate may.
    const std::string own = wire::WorkerPartition(options_.job_id, r.worker_id);
    if (results_.PartitionOf(r.publication) != own) {
      CountImpostor("result", r.worker_id, "from a writer outside the worker's partition");
      continue;
    }
    scheduler_.Accept(std::move(r.body), hook);
  }
}

bool DdsEvaluator::ValidResult(const wire::Received<pb::Result>& r) {
  if (!r.parsed || r.body.task_id() != r.task_id || r.body.worker_id() != r.worker_id) {
    ++malformed_;
    spdlog::warn("dds: malformed result from '{}' (task {}) dropped (malformed {})", r.worker_id,
                 r.task_id, malformed_);
    return false;
  }
  if (r.job_id != options_.job_id || r.body.job_id() != options_.job_id) {
    ++foreign_;
    spdlog::warn("dds: result of job '{}' from '{}' ignored (foreign {})", r.body.job_id(),
                 r.worker_id, foreign_);
    return false;
  }
  return true;
}

}  // namespace ramone::coordinator

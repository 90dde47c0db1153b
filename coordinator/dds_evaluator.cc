#include "coordinator/dds_evaluator.h"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <tuple>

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
// Per wake-up: status takes at most (a flood is drained, parsing is cheap), and ids admitted to
// the table at most, in all and from any one participant (each needs a task writer, about a
// millisecond of DDS work; unbounded, a flood of new ids from one process would hold a wake-up
// for seconds, starve real workers' heartbeats and outnumber their admissions).
constexpr int kStatusTakesPerWake = 256;
constexpr uint32_t kJoinsPerWake = 32;
constexpr uint32_t kJoinsPerParticipantPerWake = 8;

// Seconds as a steady-clock duration, capped at about 30 years (no overflow in time_point sums).
std::chrono::steady_clock::duration Seconds(double s) {
  return std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(std::min(s, 1e9)));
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

bool BackendServes(pb::BackendKind backend, pb::Objective objective) {
  switch (objective) {
    case pb::OBJECTIVE_EPISODE:
      return backend == pb::BACKEND_SIM || backend == pb::BACKEND_ROBOT;
    case pb::OBJECTIVE_GAIT_DESIGN:
      return backend == pb::BACKEND_SIM;
    case pb::OBJECTIVE_SPHERE:
    case pb::OBJECTIVE_ELLIPSOID:
    case pb::OBJECTIVE_ROSENBROCK:
    case pb::OBJECTIVE_RASTRIGIN:
      return backend == pb::BACKEND_ANALYTIC;
    default:
      return false;
  }
}

bool TaskServedBy(pb::BackendKind backend, const pb::Task& task) {
  if (task.objective() == pb::OBJECTIVE_EPISODE) {
    return task.has_sim_gate() ? backend == pb::BACKEND_ROBOT : backend == pb::BACKEND_SIM;
  }
  return BackendServes(backend, task.objective());
}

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
      next_writer_tag_(kFirstWriterTag),
      session_base_(SessionBase()),
      next_wire_id_(session_base_ + 1),
      batch_first_wire_id_(next_wire_id_) {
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
  for (auto& [id, w] : workers_) {
    if (w.tag == 0) continue;
    try {
      waitset_.Detach(w.tasks->matched_condition());
    } catch (const std::exception& e) {
      spdlog::warn("dds: {}", e.what());
    }
  }
  spdlog::info("dds: final counts: {}, wakeups {}", Summary(), wakeups());
}

std::function<void()> DdsEvaluator::Waker() {
  return [target = wake_target_] {
    std::lock_guard<std::mutex> lock(target->mutex);
    if (target->guard != nullptr) target->guard->Trigger();
  };
}

uint32_t DdsEvaluator::live_workers() const {
  uint32_t n = 0;
  for (const auto& [id, w] : workers_) n += w.alive && bindings_.confirmed(id) ? 1 : 0;
  return n;
}

bool DdsEvaluator::Serves(const Worker& w) const {
  return options_.objective == pb::OBJECTIVE_UNSPECIFIED ||
         BackendServes(w.status.backend(), options_.objective);
}

uint32_t DdsEvaluator::serving_workers() const {
  uint32_t n = 0;
  for (const auto& [id, w] : workers_) n += w.alive && bindings_.confirmed(id) && Serves(w) ? 1 : 0;
  return n;
}

uint32_t DdsEvaluator::robot_workers() const {
  uint32_t n = 0;
  for (const auto& [id, w] : workers_) {
    n += w.alive && bindings_.confirmed(id) && w.status.backend() == pb::BACKEND_ROBOT ? 1 : 0;
  }
  return n;
}

std::string DdsEvaluator::LiveBackends() const {
  std::map<std::string, uint32_t> by_backend;
  for (const auto& [id, w] : workers_) {
    if (w.alive) ++by_backend[pb::BackendKind_Name(w.status.backend())];
  }
  std::string out;
  for (const auto& [name, n] : by_backend)
    out += (out.empty() ? "" : ", ") + std::to_string(n) + " " + name;
  return out.empty() ? "none" : out;
}

bool DdsEvaluator::MakeRoom(const std::string& id) {
  if (workers_.size() < options_.max_workers) return true;
  // Forget the worker gone longest; else the live one heard from least recently that has not
  // been confirmed (it holds no task: a flood of ids that only heartbeat); never a confirmed one.
  auto victim = workers_.end();
  for (auto w = workers_.begin(); w != workers_.end(); ++w) {
    if (!w->second.alive && (victim == workers_.end() || victim->second.alive ||
                             w->second.gone_since < victim->second.gone_since)) {
      victim = w;
    } else if (w->second.alive && !bindings_.confirmed(w->first) &&
               (victim == workers_.end() ||
                (victim->second.alive && w->second.last_seen < victim->second.last_seen))) {
      victim = w;
    }
  }
  if (victim == workers_.end()) {
    if (stats_.refused++ % 1000 == 0) {
      spdlog::warn(
          "dds: worker table full ({} confirmed live workers): status of new worker '{}' "
          "dropped (refused {})",
          workers_.size(), id, stats_.refused);
    }
    return false;
  }
  Forget(victim->first);
  return true;
}

void DdsEvaluator::Forget(const std::string& id) {
  bindings_.Forget(id);
  auto it = workers_.find(id);
  if (it == workers_.end()) return;
  if (it->second.tag != 0) {
    waitset_.Detach(it->second.tasks->matched_condition());
    writer_tags_.erase(it->second.tag);
  }
  workers_.erase(it);  // frees its task writer
  ++stats_.forgotten;
}

void DdsEvaluator::ForgetGone() {
  const auto now = Clock::now();
  const auto after = std::chrono::duration<double>(options_.forget_after_s);
  std::vector<std::string> gone;
  for (const auto& [id, w] : workers_) {
    if (!w.alive && now - w.gone_since > after) gone.push_back(id);
  }
  for (const auto& id : gone) Forget(id);
}

std::string DdsEvaluator::Summary() const {
  std::ostringstream s;
  s << "live workers " << live_workers();
  const std::pair<const char*, uint64_t> counts[] = {
      {"results", stats_.results},           {"malformed", stats_.malformed},
      {"unknown", stats_.unknown},           {"duplicates", stats_.duplicates},
      {"foreign", stats_.foreign},           {"reassigned", stats_.reassigned},
      {"aborted", stats_.aborted},           {"missed", stats_.missed},
      {"workers lost", stats_.workers_lost}, {"forgotten", stats_.forgotten},
      {"refused", stats_.refused},           {"deferred", stats_.deferred},
      {"impostors", stats_.impostors},       {"over quota", stats_.over_quota}};
  for (const auto& [name, n] : counts) s << ", " << name << " " << n;
  return s.str();
}

void DdsEvaluator::WaitForWorkers(uint32_t n, double timeout_s) {
  const auto start = Clock::now();
  const auto give_up = start + Seconds(timeout_s);
  auto next_log = start + Seconds(options_.wait_log_s);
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
      next_log += Seconds(options_.wait_log_s);
    }
    Poll(nullptr, std::min(give_up, next_log));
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
  batch.holders.resize(tasks.size());
  batch.retried.assign(tasks.size(), false);
  batch.speculative.assign(tasks.size(), false);
  for (size_t i = 0; i < tasks.size(); ++i) batch.pending.push_back(i);
  attempts_.clear();
  batch_first_wire_id_ = next_wire_id_;
  const ScopedAttach results_attached(&waitset_, results_.condition(), kResultsTag);

  auto next_log = Clock::now() + Seconds(options_.wait_log_s);
  auto served_at = Clock::now();  // the last time a serving worker was live
  auto robot_at = Clock::now();   // ... a robot worker, for a batch of robot tasks
  const auto no_server_limit = std::chrono::duration<double>(options_.startup_timeout_s);
  const bool robot_batch =
      std::any_of(tasks.begin(), tasks.end(), [](const pb::Task& t) { return t.has_sim_gate(); });
  while (batch.done < tasks.size()) {
    if (waitset_.shutdown_requested()) throw std::runtime_error("dds: stopped");
    if (serving_workers() > 0) {
      served_at = Clock::now();
    } else if (Clock::now() - served_at > no_server_limit) {
      throw std::runtime_error(fmt::format(
          "dds: no worker able to serve job {} for {} s with {} task(s) left (live: {})",
          options_.job_id, options_.startup_timeout_s, tasks.size() - batch.done, LiveBackends()));
    }
    if (!robot_batch || robot_workers() > 0) {
      robot_at = Clock::now();
    } else if (Clock::now() - robot_at > no_server_limit) {
      throw std::runtime_error(fmt::format(
          "dds: no robot worker for job {}'s robot trials for {} s with {} task(s) left (live: {})",
          options_.job_id, options_.startup_timeout_s, tasks.size() - batch.done, LiveBackends()));
    }
    Dispatch(&batch);
    // Wake for the next log line, and for the no-worker limits while they run.
    auto until = next_log;
    if (serving_workers() == 0) {
      until = std::min(until, served_at + Seconds(options_.startup_timeout_s));
    }
    if (robot_batch && robot_workers() == 0) {
      until = std::min(until, robot_at + Seconds(options_.startup_timeout_s));
    }
    Poll(&batch, until);
    if (Clock::now() >= next_log) {
      spdlog::info("dds: batch {}/{} done, {} waiting for a worker; {}", batch.done, tasks.size(),
                   batch.pending.size(), Summary());
      next_log = Clock::now() + Seconds(options_.wait_log_s);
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

DdsEvaluator::Clock::time_point DdsEvaluator::NextEvent(const Batch* batch) const {
  auto next = Clock::time_point::max();
  // Deadlines are expired during a batch only (a batch that threw may leave some live).
  for (const auto& [wire_id, a] : attempts_) {
    if (batch != nullptr && a.live) next = std::min(next, a.deadline);
  }
  const auto now = Clock::now();
  const bool waiting = batch != nullptr && !batch->pending.empty();
  const auto silent = Seconds(options_.worker_timeout_s);
  const auto forget = Seconds(options_.forget_after_s);
  for (const auto& [id, w] : workers_) {
    if (!w.alive) {
      next = std::min(next, w.gone_since + forget);
      continue;
    }
    next = std::min(next, w.last_seen + silent);
    if (waiting && w.misses > 0 && w.backoff_until > now) next = std::min(next, w.backoff_until);
  }
  return next;
}

void DdsEvaluator::Poll(Batch* batch, Clock::time_point until) {
  // Wait for a condition, or until the earliest pending time; with none, without a timeout.
  const auto wake = std::min(until, NextEvent(batch));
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
      // ConfirmReaders and Dispatch below read the matches themselves.
      auto id = writer_tags_.find(tag);
      if (id == writer_tags_.end()) continue;
      auto w = workers_.find(id->second);
      if (w != workers_.end() && w->second.tasks) w->second.tasks->TakeMatchedChange();
    }
  }
  if (options_.watchdog) options_.watchdog();
  CountOverQuota();
  // Drain a flood of statuses, so that real workers' heartbeats are not starved.
  joins_this_wake_ = 0;
  joins_by_participant_.clear();
  for (int i = 0; i < kStatusTakesPerWake && HandleStatus(batch) == kTakeMax; ++i) {
  }
  if (batch != nullptr) HandleResults(batch);
  ConfirmReaders();
  ExpireWorkers(batch);
  if (batch != nullptr) ExpireDeadlines(batch);
}

void DdsEvaluator::CountOverQuota() {
  const uint64_t before = stats_.over_quota;
  stats_.over_quota = status_.refused() + results_.refused();
  // The first one, then one line per 100,000: a flood sends tens of thousands a second.
  const bool log = before == 0 || before / 100000 != stats_.over_quota / 100000;
  if (stats_.over_quota > before && log) {
    spdlog::warn(
        "dds: samples under more than {} worker ids from one writer dropped (over quota {})",
        kIdsPerWriter, stats_.over_quota);
  }
}

void DdsEvaluator::CountImpostor(const char* what, const std::string& id, const char* why) {
  ++stats_.impostors;
  // Every one of the first ten, then every hundredth: an impostor may flood.
  if (stats_.impostors <= 10 || stats_.impostors % 100 == 0) {
    spdlog::warn("dds: {} under worker id '{}' {} dropped (impostors {})", what, id, why,
                 stats_.impostors);
  }
}

size_t DdsEvaluator::HandleStatus(Batch* batch) {
  std::vector<wire::Received<pb::WorkerStatus>> samples = status_.Take<pb::WorkerStatus>(kTakeMax);
  for (auto& r : samples) {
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
    // Admitting an id costs a task writer: a bounded number per wake-up. A deferred id's next
    // heartbeat (every 250 ms) tries again; a worker already in the table is never deferred.
    const bool needs_writer = known == workers_.end() || !known->second.tasks;
    if (needs_writer) {
      const wire::ParticipantKey from =
          status_.SenderOf(r.publication).value_or(wire::ParticipantKey{});
      uint32_t& from_joins = joins_by_participant_[from];
      if (joins_this_wake_ >= kJoinsPerWake || from_joins >= kJoinsPerParticipantPerWake) {
        if (stats_.deferred++ % 100000 == 0) {
          spdlog::warn(
              "dds: new worker '{}' deferred: more new ids than are admitted per wake-up "
              "(deferred {})",
              r.worker_id, stats_.deferred);
        }
        continue;
      }
      ++from_joins;
    }
    // A new id needs room in the table before it is bound (bindings are dropped with entries).
    if (known == workers_.end()) {
      if (!MakeRoom(r.worker_id)) continue;
      known = workers_.find(r.worker_id);
    }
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
      try {
        if (!w.tasks) {
          ++joins_this_wake_;
          w.tasks = std::make_unique<wire::EnvelopeWriter>(
              participant_, wire::Channel::kTask,
              wire::WorkerPartition(options_.job_id, r.worker_id));
          // Its reader's match wakes the waitset.
          waitset_.Attach(w.tasks->matched_condition(), next_writer_tag_);
          w.tag = next_writer_tag_++;
          writer_tags_[w.tag] = r.worker_id;
        }
      } catch (const std::exception& e) {
        // DDS out of resources for yet another writer: drop the status, never die.
        ++stats_.malformed;
        spdlog::warn("dds: status of worker '{}' dropped: {}", r.worker_id, e.what());
        Forget(r.worker_id);
        continue;
      }
      // Every join is logged while the table is small; in a flood, every 1000th.
      if (workers_.size() <= 64 || joins_ % 1000 == 0) {
        spdlog::info("dds: worker {} joined ({} on {}, pid {}, {} slot(s), version {}; {} known)",
                     r.worker_id, pb::BackendKind_Name(r.body.backend()), r.body.host(),
                     r.body.pid(), r.body.slots(), r.body.version(), workers_.size());
      }
      ++joins_;
      w.alive = true;
      w.misses = 0;
      w.answered = 0;
      w.in_flight = 0;
    }
    w.status = std::move(r.body);
    w.last_seen = Clock::now();
  }
  return samples.size();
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
    // Written in the worker's own partition: under DDS Security only its certificate may.
    const std::string own = wire::WorkerPartition(options_.job_id, r.worker_id);
    if (results_.PartitionOf(r.publication) != own) {
      CountImpostor("result", r.worker_id, "from a writer outside the worker's partition");
      continue;
    }
    Attempt& a = it->second;
    auto sender = workers_.find(r.worker_id);
    if (sender != workers_.end()) {
      sender->second.misses = 0;  // it answers: no more backoff
      ++sender->second.answered;
      // A result from the bound participant is as good a sign of life as a heartbeat.
      if (sender->second.alive) sender->second.last_seen = Clock::now();
    }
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
    const pb::Task& task = (*batch->tasks)[a.index];
    if (r.body.aborted()) {
      // A robot trial that was aborted has no cost: assign the task again (up to
      // max_attempts, after which the job stops as for an unanswered task).
      ++stats_.aborted;
      spdlog::warn("dds: task {} aborted on {} ({}), assigning it again", r.task_id, r.worker_id,
                   r.body.episode().abort_reason());
      r.body.set_task_id(task.task_id());
      OnResult(task, a.attempt, &r.body);
      Requeue(&a, batch);
      continue;
    }
    pb::Result result = std::move(r.body);
    result.set_task_id(task.task_id());
    OnResult(task, a.attempt, &result);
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
  ForgetGone();
}

void DdsEvaluator::LoseWorker(const std::string& id, const char* why, Batch* batch) {
  Worker& w = workers_.at(id);
  w.alive = false;
  w.in_flight = 0;
  w.gone_since = Clock::now();
  ++stats_.workers_lost;
  size_t requeued = 0;
  for (auto& [wire_id, a] : attempts_) {
    if (a.live && a.worker_id == id) {
      a.live = false;
      if (batch != nullptr) {
        batch->retried[a.index] = true;
        Requeue(&a, batch);
        ++requeued;
      }
    }
  }
  // Workers that never answered (a flood of fake ids) are lost quietly after the first 64.
  if (w.answered > 0 || requeued > 0 || stats_.workers_lost <= 64 ||
      stats_.workers_lost % 1000 == 0) {
    spdlog::warn("dds: worker {} lost ({}), {} task(s) assigned again; {} live (lost {})", id, why,
                 requeued, live_workers(), stats_.workers_lost);
  }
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
    a.live = false;
    if (batch->results[a.index].has_value()) {
      // Answered by another worker (a speculative copy): no miss, only the capacity back.
      auto wit = workers_.find(a.worker_id);
      if (wit != workers_.end() && wit->second.in_flight > 0) --wit->second.in_flight;
      continue;
    }
    ++stats_.missed;
    batch->retried[a.index] = true;
    auto wit = workers_.find(a.worker_id);
    double backoff = 0;
    if (wit != workers_.end()) {
      Worker& w = wit->second;
      if (w.in_flight > 0) --w.in_flight;
      // Back off: the missed deadline's length (the sim or the robot timeout) * 2^(misses - 1),
      // capped; one probe task after it.
      ++w.misses;
      backoff =
          std::min(options_.max_backoff_s,
                   a.timeout_s * std::ldexp(1.0, static_cast<int>(std::min(w.misses - 1, 30u))));
      w.backoff_until =
          now + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(backoff));
    }
    if (stats_.missed <= 64 || stats_.missed % 1000 == 0) {
      spdlog::warn(
          "dds: task {} not answered by {} within {} s, assigning it again; {} backed off {} s "
          "(missed {})",
          wire_id, a.worker_id, a.timeout_s, a.worker_id, backoff, stats_.missed);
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
      // Logged while the table is small; a flood of ids would flood the log.
      if (workers_.size() <= 64) {
        spdlog::info("dds: worker {} reads its tasks; {} live", id, live_workers());
      }
    }
  }
}

int64_t DdsEvaluator::FreeCapacity(const std::string& id, const Worker& w, const pb::Task& task,
                                   Clock::time_point now) const {
  if (!w.alive || !TaskServedBy(w.status.backend(), task) || !w.tasks || !bindings_.confirmed(id)) {
    return 0;
  }
  int64_t capacity =
      static_cast<int64_t>(std::max<uint32_t>(w.status.slots(), 1)) * options_.tasks_per_slot;
  // A robot runs one trial at a time; a second one queued would wait out its deadline there.
  if (w.status.backend() == pb::BACKEND_ROBOT) capacity = 1;
  if (w.misses > 0) {
    if (now < w.backoff_until) return 0;  // backed off after a missed deadline
    capacity = 1;                         // then probed with one task at a time
  } else if (w.answered == 0) {
    capacity = 1;  // not answered yet: one task until it does
  }
  const int64_t free = capacity - static_cast<int64_t>(w.in_flight);
  if (free <= 0 || w.tasks->MatchedReaders() == 0) return 0;
  return free;
}

void DdsEvaluator::Dispatch(Batch* batch) {
  if (batch->pending.empty()) return;
  // Work on a copy: a failed send re-queues into batch->pending.
  const std::vector<size_t> todo = std::move(batch->pending);
  batch->pending.clear();
  std::vector<size_t> left;
  const auto deadline_after = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(options_.task_timeout_s));
  const auto robot_deadline_after = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(options_.robot_task_timeout_s));
  // Live workers, checked once per round; whether any that answered is live.
  const auto now = Clock::now();
  std::vector<std::pair<Worker*, std::string>> usable;
  for (auto& [id, w] : workers_) {
    if (w.alive) usable.emplace_back(&w, id);
  }
  // Ids per participant, per usable worker: a worker process has one; a participant speaking
  // for many ids (a flood, fakes) is offered a task after every worker that speaks for fewer.
  std::vector<int64_t> sharing(usable.size(), 1);
  {
    std::vector<std::optional<wire::ParticipantKey>> of(usable.size());
    std::map<wire::ParticipantKey, int64_t> ids_of_participant;
    for (size_t k = 0; k < usable.size(); ++k) {
      of[k] = bindings_.participant(usable[k].second);
      if (of[k].has_value()) ++ids_of_participant[*of[k]];
    }
    for (size_t k = 0; k < usable.size(); ++k) {
      if (of[k].has_value()) sharing[k] = ids_of_participant[*of[k]];
    }
  }
  // A live worker that answered, per objective and kind (robot task or not).
  std::map<std::pair<pb::Objective, bool>, bool> proven_by_kind;
  const auto any_proven = [&](const pb::Task& task) {
    const std::pair<pb::Objective, bool> kind{task.objective(), task.has_sim_gate()};
    auto it = proven_by_kind.find(kind);
    if (it != proven_by_kind.end()) return it->second;
    bool any = false;
    for (auto& [w, id] : usable) {
      any = any || (w->answered > 0 && w->misses == 0 && TaskServedBy(w->status.backend(), task));
    }
    return proven_by_kind[kind] = any;
  };
  for (size_t i : todo) {
    if (batch->results[i].has_value()) continue;  // a speculative copy answered it
    const pb::Task& task = (*batch->tasks)[i];
    // Workers that answered first; then those that never missed and did not hold this task;
    // then those whose participant speaks for fewer ids; then the most free capacity. A task
    // that already missed a deadline, lost its worker or has a speculative copy out waits for
    // one that answered, while any is live.
    const bool proven_live = any_proven(task);
    const bool proven_only = (batch->retried[i] || batch->speculative[i]) && proven_live;
    const std::vector<std::string>& held_by = batch->holders[i];
    Worker* best = nullptr;
    const std::string* best_id = nullptr;
    std::tuple<bool, bool, int64_t, int64_t> best_key{false, false, 0, 0};
    for (size_t k = 0; k < usable.size(); ++k) {
      auto& [w, id] = usable[k];
      const bool proven = w->answered > 0 && w->misses == 0;
      if (proven_only && !proven) continue;
      const int64_t free = FreeCapacity(id, *w, task, now);
      if (free <= 0) continue;
      const bool fresh =
          w->misses == 0 && std::find(held_by.begin(), held_by.end(), id) == held_by.end();
      const std::tuple<bool, bool, int64_t, int64_t> key{proven, fresh, -sharing[k], free};
      if (best == nullptr || key > best_key) {
        best = w;
        best_id = &id;
        best_key = key;
      }
    }
    if (best == nullptr) {
      left.push_back(i);
      continue;
    }
    std::vector<std::string>& holders = batch->holders[i];
    const bool new_holder = std::find(holders.begin(), holders.end(), *best_id) == holders.end();
    if ((new_holder && holders.size() >= options_.max_attempts) ||
        batch->attempts[i] >= 4 * options_.max_attempts) {
      throw std::runtime_error(
          fmt::format("dds: task {} assigned {} times to {} distinct workers without an answer",
                      task.task_id(), batch->attempts[i], holders.size()));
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
    if (new_holder) holders.push_back(*best_id);
    ++best->in_flight;
    const bool robot_task = task.has_sim_gate();
    attempts_[wire_id] =
        Attempt{i,
                *best_id,
                Clock::now() + (robot_task ? robot_deadline_after : deadline_after),
                true,
                robot_task ? options_.robot_task_timeout_s : options_.task_timeout_s,
                out.attempt()};
    if (!std::get<0>(best_key) && proven_live) {
      // A worker that has not answered (or is on probe) gets a copy; the task stays pending for
      // the workers that answered, so one that never answers delays nothing.
      batch->speculative[i] = true;
      left.push_back(i);
    }
  }
  left.insert(left.end(), batch->pending.begin(), batch->pending.end());
  std::sort(left.begin(), left.end());
  left.erase(std::unique(left.begin(), left.end()), left.end());
  batch->pending = std::move(left);
}

}  // namespace ramone::coordinator

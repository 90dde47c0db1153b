#include "worker/worker_service.h"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <stdexcept>

namespace ramone::worker {

namespace {

using Clock = std::chrono::steady_clock;
constexpr dds_attach_t kTasksTag = 1;

std::size_t CheckedSlots(uint32_t slots) {
  if (slots < 1 || slots > 256) {
    throw std::invalid_argument("slots: must be 1..256, got " + std::to_string(slots));
  }
  return slots;
}

}  // namespace

WorkerService::WorkerService(const wire::Participant& participant, WorkerOptions options,
                             pb::BackendKind backend_kind, const BackendFactory& make_backend)
    : options_(std::move(options)),
      backend_kind_(backend_kind),
      tasks_(participant, wire::Channel::kTask,
             wire::WorkerPartition(options_.job_id, options_.worker_id)),
      results_(participant, wire::Channel::kResult,
               wire::WorkerPartition(options_.job_id, options_.worker_id)),
      status_(participant, wire::Channel::kWorkerStatus, wire::JobPartition(options_.job_id)),
      waitset_(participant),
      pool_(CheckedSlots(options_.slots), make_backend) {
  waitset_.Attach(tasks_.condition(), kTasksTag);
}

WorkerService::~WorkerService() = default;

void WorkerService::Run() {
  spdlog::info("worker {}: job {}, {} slot(s), waiting for a coordinator", options_.worker_id,
               options_.job_id, options_.slots);
  auto next_heartbeat = Clock::now();
  const auto progress_period = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(options_.progress_period_s));
  auto next_progress = Clock::now() + progress_period;
  while (!waitset_.shutdown_requested()) {
    const auto wait = std::max(next_heartbeat - Clock::now(), Clock::duration::zero());
    waitset_.Wait(std::chrono::duration_cast<std::chrono::nanoseconds>(wait).count());
    HandleTasks();
    if (Clock::now() >= next_heartbeat) {
      SendHeartbeat();
      // Until a coordinator is found, look for one more often than the heartbeat period.
      const auto period = std::chrono::milliseconds(announced_ ? wire::kHeartbeatPeriodMs : 20);
      next_heartbeat = Clock::now() + period;
    }
    if (Clock::now() >= next_progress) {
      if (done_ != logged_done_) LogProgress();
      next_progress = Clock::now() + progress_period;
    }
  }
  pool_.Stop();
  status_.Dispose(options_.worker_id);
  if (done_ != logged_done_) LogProgress();
  spdlog::info("worker {}: shut down after {} result(s), {} task(s) dropped", options_.worker_id,
               done_.load(), dropped_.load());
}

void WorkerService::HandleTasks() {
  std::vector<wire::Received<pb::Task>> got = tasks_.Take<pb::Task>();
  for (auto& r : got) {
    if (!r.has_data) continue;
    const char* why = nullptr;
    if (!r.parsed) {
      why = "malformed body";
    } else if (r.job_id != options_.job_id || r.body.job_id() != options_.job_id) {
      why = "another job";
    } else if (r.worker_id != options_.worker_id || r.body.worker_id() != options_.worker_id) {
      why = "another worker";
    } else if (r.body.task_id() != r.task_id) {
      why = "task id of envelope and body differ";
    }
    if (why != nullptr) {
      ++dropped_;
      spdlog::warn("worker {}: dropped a task from the wire ({}; envelope worker '{}' task {})",
                   options_.worker_id, why, r.worker_id, r.task_id);
      continue;
    }
    const uint64_t task_id = r.body.task_id();
    pool_.Submit(std::move(r.body), [this, task_id](pb::Result result) {
      result.set_task_id(task_id);
      Send(std::move(result));
    });
  }
}

void WorkerService::SendHeartbeat() {
  // Announce only once a coordinator reads results, so that no result is sent into the void.
  if (results_.MatchedReaders() == 0) {
    if (announced_) {
      spdlog::warn(
          "worker {}: coordinator gone (no result reader matched) after {} result(s); "
          "waiting for a coordinator",
          options_.worker_id, done_.load());
      announced_ = false;
    }
    return;
  }
  if (!announced_) {
    spdlog::info("worker {}: coordinator found, announcing", options_.worker_id);
    announced_ = true;
  }
  pb::WorkerStatus s;
  s.set_worker_id(options_.worker_id);
  s.set_job_id(options_.job_id);
  s.set_backend(backend_kind_);
  s.set_slots(options_.slots);
  const uint64_t taken = pool_.taken();
  s.set_free_slots(taken >= options_.slots ? 0 : options_.slots - static_cast<uint32_t>(taken));
  s.set_version(options_.version);
  s.set_host(options_.host);
  s.set_pid(static_cast<uint32_t>(getpid()));
  s.set_tasks_done(done_);
  s.set_tasks_dropped(dropped_);
  status_.Send(options_.worker_id, 0, options_.job_id, s);
}

void WorkerService::LogProgress() {
  const uint64_t done = done_;
  const size_t queued = pool_.queued();
  const double mean_s =
      done > 0 ? static_cast<double>(busy_ns_.load()) * 1e-9 / static_cast<double>(done) : 0.0;
  spdlog::info(
      "worker {}: progress: {} results served (+{}), mean evaluation {:.3f} s, {} "
      "dropped, {} queued",
      options_.worker_id, done, done - logged_done_, mean_s, dropped_.load(), queued);
  logged_done_ = done;
}

void WorkerService::Send(pb::Result result) {
  const uint64_t task_id = result.task_id();
  result.set_job_id(options_.job_id);
  result.set_worker_id(options_.worker_id);
  try {
    results_.Send(options_.worker_id, task_id, options_.job_id, result);
    // The backend set result.wall_time, the time the evaluation took.
    busy_ns_ += static_cast<uint64_t>(std::llround(result.wall_time() * 1e9));
    ++done_;
  } catch (const std::exception& e) {
    // The coordinator assigns the task again when no result comes.
    spdlog::error("worker {}: result of task {} not sent: {}", options_.worker_id, task_id,
                  e.what());
  }
}

}  // namespace ramone::worker

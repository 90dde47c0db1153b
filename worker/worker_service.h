#pragma once

#include <atomic>
#include <cstdint>
#include <string>

#include "proto/dds_channel.h"
#include "proto/dds_participant.h"
#include "proto/dds_waitset.h"
#include "proto/task.pb.h"
#include "worker/backend.h"
#include "worker/backend_pool.h"

namespace ramone::worker {

struct WorkerOptions {
  std::string job_id = "sweep";  // status in "ramone/<job>"; tasks, results "ramone/<job>/<worker>"
  std::string worker_id;         // unique on the domain; [A-Za-z0-9_.:-], 1..64 characters
  uint32_t slots = 1;            // evaluation threads, one backend each
  std::string version;
  std::string host;
  double progress_period_s = 30;  // a progress line this often while results are served
};

// The worker's side of the wire. Run() takes the tasks addressed to this worker
// (Task topic, partition of this worker), evaluates them in arrival order on
// `slots` threads (a worker::BackendPool, each thread with its own backend built on it), and writes
// every Result to the job partition. It heartbeats a WorkerStatus every kHeartbeatPeriodMs once a
// coordinator's result reader is matched. A task whose envelope or body names another job or
// worker, or whose body does not parse, is dropped, logged and counted
// (WorkerStatus::tasks_dropped). A backend that throws gives a Result with `error` set and cost
// +inf, never a dead worker.
//
// Logs: when a coordinator is found, when it goes away (its result reader no longer matched:
// the worker keeps waiting for the next one), and every progress_period_s while serving
// ("progress: N results served (+n), mean evaluation 0.84 s, D dropped, Q queued").
//
// Shutdown() (any thread) ends Run(): running evaluations finish and are sent,
// queued ones are abandoned (the coordinator assigns them again), the status
// instance is disposed so the coordinator sees the worker leave at once.
// Throws std::invalid_argument for bad options, DdsError when DDS fails.
class WorkerService {
 public:
  WorkerService(const wire::Participant& participant, WorkerOptions options,
                pb::BackendKind backend_kind, const BackendFactory& make_backend);
  ~WorkerService();
  WorkerService(const WorkerService&) = delete;
  WorkerService& operator=(const WorkerService&) = delete;

  void Run();
  void Shutdown() { waitset_.Shutdown(); }

  uint64_t tasks_done() const { return done_; }
  uint64_t tasks_dropped() const { return dropped_; }

 private:
  void HandleTasks();
  void SendHeartbeat();
  void Send(pb::Result result);  // on the pool thread that evaluated the task
  void LogProgress();

  const WorkerOptions options_;
  const pb::BackendKind backend_kind_;
  wire::EnvelopeReader tasks_;
  wire::EnvelopeWriter results_;
  wire::EnvelopeWriter status_;
  wire::Waitset waitset_;
  std::atomic<uint64_t> done_{0};
  std::atomic<uint64_t> dropped_{0};
  std::atomic<uint64_t> busy_ns_{0};  // evaluation time summed over the results sent
  bool announced_ = false;
  uint64_t logged_done_ = 0;
  BackendPool pool_;  // last: its threads stop before the members they send through go
};

}  // namespace ramone::worker

#pragma once

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <utility>
#include <vector>

#include "proto/task.pb.h"
#include "worker/backend.h"

namespace ramone::worker {

// A fixed pool of threads, each owning one Backend made by `factory` on that thread (an ODE
// world is built on the thread that steps it, once, and reused for every task that thread
// takes): the coordinator's in-process threads and a worker's slots. Tasks are taken in the
// order they were submitted by whichever thread is free; a backend that throws gives a Result
// with the task's ids, cost +inf and `error` "backend threw: ...". Each task's `done` runs on the
// thread that evaluated it.
//
// The constructor waits until every thread has its backend; it throws std::invalid_argument for
// threads == 0 or a factory that returns null, and rethrows the first thing the factory throws.
// Stop() (also the destructor's) lets running evaluations finish (their `done` runs) and
// abandons the queued ones.
class BackendPool {
 public:
  using Done = std::function<void(pb::Result)>;

  BackendPool(std::size_t threads, const BackendFactory& factory);
  ~BackendPool();
  BackendPool(const BackendPool&) = delete;
  BackendPool& operator=(const BackendPool&) = delete;

  void Submit(pb::Task task, Done done);  // any thread
  void Stop();                            // any thread but a pool thread; idempotent

  std::size_t threads() const { return threads_.size(); }
  std::size_t queued() const;
  std::size_t taken() const;  // evaluating or queued

 private:
  void Loop(Backend* backend);

  std::vector<std::unique_ptr<Backend>> backends_;
  std::vector<std::thread> threads_;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  // Guarded by mu_.
  std::deque<std::pair<pb::Task, Done>> queue_;
  std::size_t busy_ = 0;
  bool stopping_ = false;
};

}  // namespace ramone::worker

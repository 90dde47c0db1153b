#pragma once

#include <condition_variable>
#include <cstddef>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "coordinator/evaluator.h"
#include "worker/backend.h"

namespace ramone::coordinator {

// Runs tasks in-process on a fixed pool of N threads. Each thread owns one
// Backend made by `factory` on that thread (so a sim backend's ODE world is built
// on the thread that steps it, once, and reused for every task that thread takes). EvaluateBatch
// hands tasks out in index order to whichever thread is free and returns the results in the order
// of `tasks`; a backend that throws gives a Result with `error` set and cost +inf. One batch at a
// time: EvaluateBatch is not reentrant.
//
// Throws std::invalid_argument for threads == 0 or a factory that returns null, and
// rethrows what the factory throws.
class LocalEvaluator final : public Evaluator {
 public:
  using BackendFactory = worker::BackendFactory;

  LocalEvaluator(std::size_t threads, const BackendFactory& factory);
  ~LocalEvaluator() override;
  LocalEvaluator(const LocalEvaluator&) = delete;
  LocalEvaluator& operator=(const LocalEvaluator&) = delete;

  std::vector<pb::Result> EvaluateBatch(const std::vector<pb::Task>& tasks) override;
  std::size_t threads() const { return backends_.size(); }

 private:
  void Run(std::size_t slot);

  std::vector<std::unique_ptr<worker::Backend>> backends_;
  std::vector<std::thread> threads_;
  std::mutex mutex_;
  std::condition_variable work_ready_;
  std::condition_variable batch_done_;
  // Guarded by mutex_.
  const std::vector<pb::Task>* tasks_ = nullptr;
  std::vector<pb::Result>* results_ = nullptr;
  std::size_t next_ = 0;
  std::size_t done_ = 0;
  bool stop_ = false;
  std::size_t ready_ = 0;
  std::exception_ptr init_error_;
};

}  // namespace ramone::coordinator

#include "coordinator/local_evaluator.h"

#include <exception>
#include <limits>
#include <stdexcept>
#include <string>

namespace ramone::coordinator {

LocalEvaluator::LocalEvaluator(std::size_t threads, const BackendFactory& factory) {
  if (threads == 0) throw std::invalid_argument("LocalEvaluator: threads must be >= 1");
  backends_.resize(threads);
  // Each thread makes its own backend (ODE worlds must be built on the thread that steps them).
  for (std::size_t i = 0; i < threads; ++i) {
    threads_.emplace_back([this, i, &factory] {
      std::unique_ptr<worker::Backend> backend;
      std::exception_ptr error;
      try {
        backend = factory();
        if (!backend) throw std::invalid_argument("LocalEvaluator: backend factory returned null");
      } catch (...) {
        error = std::current_exception();
      }
      {
        std::lock_guard lock(mutex_);
        backends_[i] = std::move(backend);
        if (error && !init_error_) init_error_ = error;
        ++ready_;
      }
      batch_done_.notify_all();
      if (!error) Run(i);
    });
  }
  std::unique_lock lock(mutex_);
  batch_done_.wait(lock, [&] { return ready_ == threads; });
  if (init_error_) {
    stop_ = true;
    lock.unlock();
    work_ready_.notify_all();
    for (auto& t : threads_) t.join();
    std::rethrow_exception(init_error_);
  }
}

LocalEvaluator::~LocalEvaluator() {
  if (threads_.empty() || !threads_.front().joinable()) return;
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  work_ready_.notify_all();
  for (auto& t : threads_) t.join();
}

std::vector<pb::Result> LocalEvaluator::EvaluateBatch(const std::vector<pb::Task>& tasks) {
  std::vector<pb::Result> results(tasks.size());
  if (tasks.empty()) return results;
  std::unique_lock lock(mutex_);
  tasks_ = &tasks;
  results_ = &results;
  next_ = 0;
  done_ = 0;
  work_ready_.notify_all();
  batch_done_.wait(lock, [&] { return done_ == tasks.size(); });
  tasks_ = nullptr;
  results_ = nullptr;
  lock.unlock();
  for (std::size_t i = 0; i < tasks.size(); ++i) OnResult(tasks[i], 0, &results[i]);
  return results;
}

void LocalEvaluator::Run(std::size_t slot) {
  worker::Backend& backend = *backends_[slot];
  std::unique_lock lock(mutex_);
  while (true) {
    work_ready_.wait(lock, [&] { return stop_ || (tasks_ && next_ < tasks_->size()); });
    if (stop_) return;
    const std::size_t index = next_++;
    const pb::Task& task = (*tasks_)[index];
    pb::Result& out = (*results_)[index];
    lock.unlock();
    // Evaluate outside the lock; a throwing backend becomes an error result.
    try {
      out = backend.Evaluate(task);
    } catch (const std::exception& e) {
      out.Clear();
      out.set_task_id(task.task_id());
      out.set_job_id(task.job_id());
      out.set_cost(std::numeric_limits<double>::infinity());
      out.set_error(std::string("backend threw: ") + e.what());
    }
    lock.lock();
    if (++done_ == tasks_->size()) batch_done_.notify_one();
  }
}

}  // namespace ramone::coordinator

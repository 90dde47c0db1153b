#include "coordinator/local_evaluator.h"

#include <exception>
#include <limits>
#include <stdexcept>
#include <string>

namespace ramone::coordinator {

LocalEvaluator::LocalEvaluator(std::size_t threads, const BackendFactory& factory) {
  if (threads == 0) throw std::invalid_argument("LocalEvaluator: threads must be >= 1");
  for (std::size_t i = 0; i < threads; ++i) {
    auto backend = factory();
    if (!backend) throw std::invalid_argument("LocalEvaluator: backend factory returned null");
    backends_.push_back(std::move(backend));
  }
  for (std::size_t i = 0; i < threads; ++i) threads_.emplace_back([this, i] { Run(i); });
}

LocalEvaluator::~LocalEvaluator() {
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

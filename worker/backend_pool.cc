#include "worker/backend_pool.h"

#include <exception>
#include <limits>
#include <stdexcept>
#include <string>

namespace ramone::worker {

BackendPool::BackendPool(std::size_t threads, const BackendFactory& factory) {
  if (threads == 0) throw std::invalid_argument("backend pool: threads must be >= 1");
  backends_.resize(threads);
  std::exception_ptr error;
  std::size_t ready = 0;
  for (std::size_t i = 0; i < threads; ++i) {
    threads_.emplace_back([this, i, &factory, &error, &ready] {
      std::unique_ptr<Backend> backend;
      std::exception_ptr e;
      try {
        backend = factory();
        if (!backend) throw std::invalid_argument("backend factory returned null");
      } catch (...) {
        e = std::current_exception();
      }
      {
        std::lock_guard lock(mu_);
        backends_[i] = std::move(backend);
        if (e && !error) error = e;
        ++ready;
      }
      cv_.notify_all();
      if (!e) Loop(backends_[i].get());
    });
  }
  std::unique_lock lock(mu_);
  cv_.wait(lock, [&] { return ready == threads; });
  lock.unlock();
  if (error) {
    Stop();
    std::rethrow_exception(error);
  }
}

BackendPool::~BackendPool() { Stop(); }

void BackendPool::Stop() {
  {
    std::lock_guard lock(mu_);
    stopping_ = true;
    queue_.clear();
  }
  cv_.notify_all();
  for (std::thread& t : threads_) {
    if (t.joinable()) t.join();
  }
}

void BackendPool::Submit(pb::Task task, Done done) {
  {
    std::lock_guard lock(mu_);
    if (stopping_) return;
    queue_.emplace_back(std::move(task), std::move(done));
  }
  cv_.notify_one();
}

std::size_t BackendPool::queued() const {
  std::lock_guard lock(mu_);
  return queue_.size();
}

std::size_t BackendPool::taken() const {
  std::lock_guard lock(mu_);
  return busy_ + queue_.size();
}

void BackendPool::Loop(Backend* backend) {
  for (;;) {
    std::pair<pb::Task, Done> job;
    {
      std::unique_lock lock(mu_);
      cv_.wait(lock, [this] { return stopping_ || !queue_.empty(); });
      if (stopping_) return;
      job = std::move(queue_.front());
      queue_.pop_front();
      ++busy_;
    }
    const pb::Task& task = job.first;
    pb::Result result;
    try {
      result = backend->Evaluate(task);
    } catch (const std::exception& e) {
      result.Clear();
      result.set_task_id(task.task_id());
      result.set_job_id(task.job_id());
      result.set_cost(std::numeric_limits<double>::infinity());
      result.set_error(std::string("backend threw: ") + e.what());
    }
    job.second(std::move(result));
    std::lock_guard lock(mu_);
    --busy_;
  }
}

}  // namespace ramone::worker

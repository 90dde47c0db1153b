#include "coordinator/local_evaluator.h"

#include <condition_variable>
#include <mutex>

namespace ramone::coordinator {

LocalEvaluator::LocalEvaluator(std::size_t threads, const BackendFactory& factory)
    : pool_(threads, factory) {}

std::vector<pb::Result> LocalEvaluator::EvaluateBatch(const std::vector<pb::Task>& tasks) {
  std::vector<pb::Result> results(tasks.size());
  std::mutex mu;
  std::condition_variable all_done;
  std::size_t done = 0;
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    pool_.Submit(tasks[i], [&, i](pb::Result r) {
      std::lock_guard lock(mu);
      results[i] = std::move(r);
      if (++done == tasks.size()) all_done.notify_one();
    });
  }
  std::unique_lock lock(mu);
  all_done.wait(lock, [&] { return done == tasks.size(); });
  lock.unlock();
  for (std::size_t i = 0; i < tasks.size(); ++i) OnResult(tasks[i], 0, &results[i]);
  return results;
}

}  // namespace ramone::coordinator

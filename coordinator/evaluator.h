#pragma once

#include <cstdint>
#include <functional>
#include <utility>
#include <vector>

#include "proto/task.pb.h"

namespace ramone::coordinator {

// Scores a batch of tasks: in-process threads (LocalEvaluator) or workers over
// DDS (DdsEvaluator). EvaluateBatch blocks until every task has a result and
// returns them in the order of `tasks`, so the caller's update is independent
// of arrival order and of how many workers took part.
class Evaluator {
 public:
  // Sees every result a worker returns for a task of the batch as it arrives, on the thread of
  // EvaluateBatch: the task (as in `tasks`), the attempt (0 for the first assignment) and the
  // result, which it may change before the batch keeps it; also the results that are not kept
  // (an aborted robot trial, assigned again). Duplicates and results for unknown tasks are
  // dropped before it. The robot stage uses it to write each trial's trace into the run
  // directory.
  using ResultHook = std::function<void(const pb::Task& task, uint32_t attempt, pb::Result*)>;

  virtual ~Evaluator() = default;
  virtual std::vector<pb::Result> EvaluateBatch(const std::vector<pb::Task>& tasks) = 0;
  // Replaces the hook (an empty function: none).
  void SetResultHook(ResultHook hook) { result_hook_ = std::move(hook); }

 protected:
  void OnResult(const pb::Task& task, uint32_t attempt, pb::Result* result) const {
    if (result_hook_) result_hook_(task, attempt, result);
  }

 private:
  ResultHook result_hook_;
};

}  // namespace ramone::coordinator

#pragma once

#include <cstddef>
#include <memory>
#include <vector>

#include "coordinator/evaluator.h"
#include "worker/backend.h"
#include "worker/backend_pool.h"

namespace ramone::coordinator {

// Runs tasks in-process on a worker::BackendPool of N threads, each with its own backend made
// by `factory` on that thread. EvaluateBatch hands tasks out in index order to whichever thread
// is free and returns the results in the order of `tasks`; a backend that throws gives a Result
// with `error` set and cost +inf. One batch at a time: EvaluateBatch is not reentrant.
//
// Throws std::invalid_argument for threads == 0 or a factory that returns null, and
// rethrows what the factory throws.
class LocalEvaluator final : public Evaluator {
 public:
  using BackendFactory = worker::BackendFactory;

  LocalEvaluator(std::size_t threads, const BackendFactory& factory);

  std::vector<pb::Result> EvaluateBatch(const std::vector<pb::Task>& tasks) override;
  std::size_t threads() const { return pool_.threads(); }

 private:
  worker::BackendPool pool_;
};

}  // namespace ramone::coordinator

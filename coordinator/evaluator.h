#pragma once

#include <vector>

#include "proto/ramone.pb.h"

namespace ramone::coordinator {

// Scores a batch of tasks: in-process threads (LocalEvaluator) or workers over
// DDS (DdsEvaluator). EvaluateBatch blocks until every task has a result and
// returns them in the order of `tasks`, so the caller's update is independent
// of arrival order and of how many workers took part.
class Evaluator {
 public:
  virtual ~Evaluator() = default;
  virtual std::vector<pb::Result> EvaluateBatch(const std::vector<pb::Task>& tasks) = 0;
};

}  // namespace ramone::coordinator

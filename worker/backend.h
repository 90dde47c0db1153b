#pragma once

#include <functional>
#include <limits>
#include <memory>

#include "proto/task.pb.h"

namespace ramone::worker {

// A backend scores one Task: the simulated robot, the physical robot, or an
// analytic test function. One backend instance serves one evaluation slot at a
// time (it may own a model and preallocated state); use one instance per thread.
//
// Evaluate never throws for a bad candidate: a fall or a non-finite state is a
// result. A task the backend cannot evaluate at all (wrong objective, wrong
// dimension) comes back with Result::error set and a cost of +infinity. Evaluate sets
// Result::wall_time (the time it took); nothing downstream sets it again.
class Backend {
 public:
  virtual ~Backend() = default;
  virtual pb::BackendKind kind() const = 0;
  virtual pb::Result Evaluate(const pb::Task& task) = 0;
};

// Makes one backend per evaluation slot (thread); called on the thread that will use it.
using BackendFactory = std::function<std::unique_ptr<Backend>()>;

// The result a backend starts from: the task's ids, and a cost of +infinity until it is
// scored.
inline pb::Result UnscoredResult(const pb::Task& task) {
  pb::Result result;
  result.set_task_id(task.task_id());
  result.set_job_id(task.job_id());
  result.set_worker_id(task.worker_id());
  result.set_cost(std::numeric_limits<double>::infinity());
  return result;
}

}  // namespace ramone::worker

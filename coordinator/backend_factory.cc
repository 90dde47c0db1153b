#include "coordinator/backend_factory.h"

#include "worker/backend_factory.h"

namespace ramone::coordinator {

LocalEvaluator::BackendFactory MakeBackendFactory(const pb::JobConfig& resolved) {
  return worker::MakeBackendFactory(resolved.objective() == pb::OBJECTIVE_EPISODE
                                        ? pb::BACKEND_SIM
                                        : pb::BACKEND_ANALYTIC);
}

}  // namespace ramone::coordinator

#include "coordinator/backend_factory.h"

#include "worker/backend_factory.h"

namespace ramone::coordinator {

LocalEvaluator::BackendFactory MakeBackendFactory(const pb::JobConfig& resolved) {
  const bool simulated = resolved.objective() == pb::OBJECTIVE_EPISODE ||
                         resolved.objective() == pb::OBJECTIVE_GAIT_DESIGN;
  return worker::MakeBackendFactory(simulated ? pb::BACKEND_SIM : pb::BACKEND_ANALYTIC);
}

}  // namespace ramone::coordinator

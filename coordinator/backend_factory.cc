#include "coordinator/backend_factory.h"

#include "coordinator/job_config.h"
#include "worker/analytic_backend.h"

namespace ramone::coordinator {

LocalEvaluator::BackendFactory MakeBackendFactory(const pb::JobConfig& resolved) {
  if (resolved.objective() == pb::OBJECTIVE_EPISODE) {
    throw ConfigError("objective: OBJECTIVE_EPISODE has no in-process backend in this build");
  }
  return [] { return std::make_unique<worker::AnalyticBackend>(); };
}

}  // namespace ramone::coordinator

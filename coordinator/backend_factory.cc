#include "coordinator/backend_factory.h"

#include <stdexcept>

#include "control/gait_library.h"
#include "worker/analytic_backend.h"
#include "worker/sim_backend.h"

namespace ramone::coordinator {

LocalEvaluator::BackendFactory MakeBackendFactory(const pb::JobConfig& resolved) {
  if (resolved.objective() == pb::OBJECTIVE_EPISODE) {
    // The built-in gait library, shared by every thread's backend; each backend builds the
    // model every task carries (the job's resolved model) once and reuses it.
    auto gaits = std::make_shared<const control::GaitLibrary>(control::DefaultGaitLibrary());
    return [gaits] { return std::make_unique<worker::SimBackend>(gaits); };
  }
  return [] { return std::make_unique<worker::AnalyticBackend>(); };
}

}  // namespace ramone::coordinator

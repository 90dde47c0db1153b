#include "coordinator/backend_factory.h"

#include <stdexcept>

#include "control/gait_library.h"
#include "sim/model_params.h"
#include "worker/analytic_backend.h"
#include "worker/sim_backend.h"

namespace ramone::coordinator {

LocalEvaluator::BackendFactory MakeBackendFactory(const pb::JobConfig& resolved) {
  if (resolved.objective() == pb::OBJECTIVE_EPISODE) {
    // The built-in gait library, shared by every thread's backend; one model per backend.
    auto gaits = std::make_shared<const control::GaitLibrary>(control::DefaultGaitLibrary());
    return [gaits] { return std::make_unique<worker::SimBackend>(sim::ModelParams{}, gaits); };
  }
  return [] { return std::make_unique<worker::AnalyticBackend>(); };
}

}  // namespace ramone::coordinator

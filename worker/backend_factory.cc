#include "worker/backend_factory.h"

#include <memory>
#include <stdexcept>

#include "control/gait_library.h"
#include "worker/analytic_backend.h"
#include "worker/sim_backend.h"

namespace ramone::worker {

BackendFactory MakeBackendFactory(pb::BackendKind kind) {
  if (kind == pb::BACKEND_SIM) {
    auto gaits = std::make_shared<const control::GaitLibrary>(control::DefaultGaitLibrary());
    return [gaits] { return std::make_unique<SimBackend>(gaits); };
  }
  if (kind == pb::BACKEND_ANALYTIC) return [] { return std::make_unique<AnalyticBackend>(); };
  throw std::invalid_argument("MakeBackendFactory: no factory for " + pb::BackendKind_Name(kind));
}

}  // namespace ramone::worker

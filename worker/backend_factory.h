#pragma once

#include "proto/task.pb.h"
#include "worker/backend.h"

namespace ramone::worker {

// The one factory of the backends that need nothing but this build: BACKEND_SIM makes a
// SimBackend on the built-in gait library (control::DefaultGaitLibrary, loaded once and shared by
// every backend the factory makes; each backend builds the model every task carries once and
// reuses it), BACKEND_ANALYTIC an AnalyticBackend. Both the worker's slots and the coordinator's
// in-process threads get their backends from here, so results do not depend on where they ran.
// Throws std::invalid_argument for any other kind (the robot backend needs its options).
BackendFactory MakeBackendFactory(pb::BackendKind kind);

}  // namespace ramone::worker

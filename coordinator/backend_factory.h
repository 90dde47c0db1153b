#pragma once

#include "coordinator/local_evaluator.h"
#include "proto/job.pb.h"

namespace ramone::coordinator {

// The in-process backend for a resolved job (worker::MakeBackendFactory): AnalyticBackend for
// the analytic objectives, SimBackend for OBJECTIVE_EPISODE.
LocalEvaluator::BackendFactory MakeBackendFactory(const pb::JobConfig& resolved);

}  // namespace ramone::coordinator

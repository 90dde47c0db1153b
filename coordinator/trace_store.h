#pragma once

#include <cstdint>
#include <filesystem>

#include "proto/task.pb.h"

namespace ramone::coordinator {

// The robot stage's trial traces in the run directory. A robot worker sends each trial's
// trace with its result (Result.trace: the two CSV files of worker/robot/trial_trace.h, zlib
// compressed), so the coordinator needs no filesystem shared with the robot's computer.

// The folder of the run directory that holds them.
inline constexpr char kRobotTraceDir[] = "robot-traces";
// The most bytes one file of a trace may decompress to (a 20 s trial at 1 kHz is about 8 MB).
inline constexpr std::size_t kMaxTraceFileBytes = std::size_t{256} << 20;

// Writes result->trace into run_dir/robot-traces as trial_<task_id>_<attempt>.csv (the samples)
// and trial_<task_id>_<attempt>_events.csv (the events), the names chosen here and never taken
// from the worker; sets result->trace_file to "robot-traces/trial_<task_id>_<attempt>.csv" and
// drops the trace's bytes (its counts stay). Returns false, changing nothing, for a result
// without a trace. Throws std::runtime_error when the trace does not decompress (corrupt, or
// a file larger than kMaxTraceFileBytes) or a file cannot be written; the result is then
// unchanged.
bool StoreRobotTrace(const std::filesystem::path& run_dir, std::uint64_t task_id,
                     std::uint32_t attempt, pb::Result* result);

}  // namespace ramone::coordinator

#include "coordinator/trace_store.h"

#include <string>

#include "coordinator/durable_file.h"
#include "proto/zlib_codec.h"

namespace ramone::coordinator {

bool StoreRobotTrace(const std::filesystem::path& run_dir, std::uint64_t task_id,
                     std::uint32_t attempt, pb::Result* result) {
  if (!result->has_trace()) return false;
  const pb::RobotTrace& t = result->trace();
  // Both decompressed (and checked) before anything is written.
  const std::string samples = wire::ZlibDecompress(t.samples(), kMaxTraceFileBytes);
  const std::string events = wire::ZlibDecompress(t.events(), kMaxTraceFileBytes);
  const std::string stem = "trial_" + std::to_string(task_id) + "_" + std::to_string(attempt);
  const std::filesystem::path dir = run_dir / kRobotTraceDir;
  std::filesystem::create_directories(dir);
  WriteFileDurably(dir / (stem + ".csv"), samples);
  WriteFileDurably(dir / (stem + "_events.csv"), events);
  result->set_trace_file(std::string(kRobotTraceDir) + "/" + stem + ".csv");
  result->mutable_trace()->clear_samples();
  result->mutable_trace()->clear_events();
  return true;
}

}  // namespace ramone::coordinator

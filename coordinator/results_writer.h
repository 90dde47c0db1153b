#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

#include "proto/checkpoint.pb.h"
#include "proto/job.pb.h"
#include "proto/task.pb.h"

// proto/results.proto's messages are declared only: a unit that builds or reads them includes
// "proto/results.pb.h" itself, so a change to results.json's shape recompiles just those units.
namespace google::protobuf {
class Message;
}  // namespace google::protobuf

namespace ramone::pb {
class ResultsFile;
class RobotStageResults;
}  // namespace ramone::pb

namespace ramone::coordinator {

// The files a run writes besides its checkpoint (coordinator/checkpoint_store.h).
inline constexpr const char* kEvaluationsFile = "evaluations.csv";
inline constexpr const char* kResultsFile = "results.json";

// evaluations.csv: its header for a resolved job (the gains' names from control::kGainFields for
// episode jobs, x0, x1, ... otherwise), and one row per evaluation: speed, kind (initial, start,
// cma, ...), generation, index, scenario, task id, x, cost, the cost told to CMA-ES, the episode's
// figures (empty for analytic results) and the error with commas and newlines replaced. Doubles
// with 17 significant digits.
std::string CsvHeader(const pb::JobConfig& config);
std::string CsvRow(double speed, const char* kind, std::int64_t generation, int index,
                   const pb::Task& task, const pb::Result& r, double told);
// Appends `text` to the file; throws std::runtime_error when it cannot.
void AppendCsv(const std::filesystem::path& path, const std::string& text);

// results.json: pb::ResultsFile (proto/results.proto) of a checkpoint's finished stages, sorted by
// speed, and of its robot stage (the keys in docs/optimiser.md).
// Each view message is derived from the run's own results (pb::Result, pb::EpisodeResult,
// pb::ScenarioSummary, pb::StageResult, pb::RobotStageResult) by DeriveScalars: a figure added to
// both a result and its view appears in results.json without a line of copying; what the view
// renames, computes or nests is filled by hand.
pb::ResultsFile Results(const pb::SweepCheckpoint& state);
pb::RobotStageResults RobotResults(const pb::RobotStageResult& r);
// Results(state) printed by Protobuf's JSON printer (proto field names, indented, the gains' keys
// sorted); throws std::runtime_error when the printer refuses.
std::string ResultsJson(const pb::SweepCheckpoint& state);

// Sets each scalar field (singular or repeated) of the view `to` from the field of the same name
// in `from`: a singular double only when finite (absent: no value), a field with presence only
// when set in `from`, an int64 count into an int32 one. A field `from` lacks, and a message field
// on either side, is left to the caller. Throws std::logic_error for a shared name whose types
// differ (a schema mistake) and std::range_error for an integer that does not fit.
void DeriveScalars(const google::protobuf::Message& from, google::protobuf::Message* to);

}  // namespace ramone::coordinator

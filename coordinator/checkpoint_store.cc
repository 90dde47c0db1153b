#include "coordinator/checkpoint_store.h"

#include <google/protobuf/util/message_differencer.h>

#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include <system_error>

#include "coordinator/cmaes.h"
#include "coordinator/final_selection.h"
#include "coordinator/job_config.h"
#include "coordinator/restart_rule.h"
#include "coordinator/results_writer.h"
#include "proto/textproto.h"
#include "spdlog/fmt/fmt.h"

namespace ramone::coordinator {
namespace {

namespace fs = std::filesystem;

// checkpoint.pb: two integrity fields first, then the body (a serialised SweepCheckpoint). They
// are SweepCheckpoint fields 30 and 31 on the wire (fixed64: the body's length and FNV-1a 64
// hash), so the whole file still parses as a SweepCheckpoint; the numbers are kept free in
// proto/checkpoint.proto for them.
constexpr std::size_t kIntegrityBytes = 20;
constexpr unsigned char kTagBodyBytes[2] = {0xf1, 0x01};  // field 30, wire type 1 (fixed64)
constexpr unsigned char kTagBodyHash[2] = {0xf9, 0x01};   // field 31, wire type 1

std::uint64_t Fnv1a(const std::string& bytes) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 0x100000001b3ull;
  }
  return h;
}

void PutFixed64(std::string* out, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) out->push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}

std::uint64_t GetFixed64(const std::string& in, std::size_t at) {
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i)
    v |= static_cast<std::uint64_t>(static_cast<unsigned char>(in[at + i])) << (8 * i);
  return v;
}

// A file of the run: a regular file of bounded size (a link to /dev/zero is refused).
std::string ReadRunFile(const fs::path& file, std::size_t cap) {
  try {
    return wire::ReadInputFile(file.string(), cap);
  } catch (const wire::InputFileError& e) {
    throw ConfigError(std::string("--resume: ") + e.what() + "; nothing was changed");
  }
}

// The checkpoint's config against the run's config.textproto (its text): the same config, and
// one that resolves to itself. An empty string, or what is wrong.
std::string ConfigProblem(const pb::JobConfig& job, const std::string& config_text,
                          const fs::path& config_path) {
  pb::JobConfig written;
  try {
    written = ParseJobConfig(config_text, config_path.string());
  } catch (const ConfigError& e) {
    return e.what();
  }
  if (written.SerializeAsString() != job.SerializeAsString()) {
    return fmt::format("its config (job {}) is not the run's {} (job {})", job.job_id(),
                       kConfigFile, written.job_id());
  }
  pb::JobConfig resolved;
  try {
    resolved = ResolveJobConfig(job, JobDefaults{});
  } catch (const ConfigError& e) {
    return std::string("its config: ") + e.what();
  }
  if (resolved.SerializeAsString() != job.SerializeAsString()) {
    // Typically a checkpoint of a build whose config had fewer fields: name what resolving adds.
    std::string diff;
    google::protobuf::util::MessageDifferencer differ;
    differ.ReportDifferencesToString(&diff);
    differ.Compare(job, resolved);
    if (const auto end = diff.find('\n'); end != std::string::npos) diff.resize(end);
    return "its config is not a resolved config (resolving it again differs: " + diff + ")";
  }
  return "";
}

// The stages done and the running stage against the config's speeds. An empty string, or what
// is wrong.
std::string StagesProblem(const pb::SweepCheckpoint& c) {
  const pb::JobConfig& job = c.config();
  const int n_stages = job.speeds_size();
  const int n = job.search().initial_size();
  if (c.stage() < 0 || c.stage() > n_stages) {
    return fmt::format("stage {} is outside [0, {}]", c.stage(), n_stages);
  }
  if (c.done_size() != c.stage()) {
    return fmt::format("{} stages done at stage {}", c.done_size(), c.stage());
  }
  for (int k = 0; k < c.done_size(); ++k) {
    if (c.done(k).speed() != job.speeds(k) || c.done(k).best_x_size() != n) {
      return fmt::format("done[{}] is not the stage of speed {}", k, job.speeds(k));
    }
  }
  if (c.stage() == n_stages && (c.has_current() || c.cmaes().dim() != 0)) {
    return "a finished run with a running stage";
  }
  if (c.has_current() && c.current().speed() != job.speeds(c.stage())) {
    return fmt::format("the running stage's speed {} is not speeds[{}]", c.current().speed(),
                       c.stage());
  }
  return "";
}

// The stages' records of the final selection (RobustnessConfig.selection_scenarios): no best
// points while it is off, else at most selection_points, each of the search's dimension; a
// selection only of a stage whose search stopped, its pick one of those points. An empty
// string, or what is wrong.
std::string SelectionProblem(const pb::SweepCheckpoint& c) {
  const pb::JobConfig& job = c.config();
  const int keep = SelectionOn(job.robustness()) ? job.robustness().selection_points() : 0;
  const int n = job.search().initial_size();
  const auto problem = [&](const pb::StageResult& s, const std::string& which) -> std::string {
    if (s.best_points_size() > keep) {
      return fmt::format("{} records {} best points, the config keeps {}", which,
                         s.best_points_size(), keep);
    }
    for (const pb::BestPoint& p : s.best_points()) {
      if (p.x_size() != n) {
        return fmt::format("{} records a best point of {} values, the search has {}", which,
                           p.x_size(), n);
      }
    }
    if (s.has_selection() && (s.stop_name().empty() || s.selection().pick() < 0 ||
                              s.selection().pick() >= s.best_points_size())) {
      return which + " has a final selection that does not belong to it";
    }
    return "";
  };
  for (int k = 0; k < c.done_size(); ++k) {
    if (std::string p = problem(c.done(k), fmt::format("done[{}]", k)); !p.empty()) return p;
  }
  return c.has_current() ? problem(c.current(), "the running stage") : "";
}

// The running stage's CMA-ES state (none, or one of the stage's running search with its
// generations and evaluations). An empty string, or what is wrong.
std::string SearchProblem(const pb::SweepCheckpoint& c) {
  if (c.cmaes().dim() == 0) return "";
  if (!c.has_current()) return "a CMA-ES state without a running stage";
  const pb::JobConfig& job = c.config();
  // The running search: the stage's first, or its last restart's (coordinator/restart_rule.h).
  const pb::StageResult& cur = c.current();
  if (cur.restarts_size() > 0 && (job.restart().rule() != pb::RESTART_IPOP ||
                                  cur.restarts_size() > job.restart().max_restarts())) {
    return fmt::format(
        "its running stage has {} restarts, which the config's restart rule does "
        "not allow",
        cur.restarts_size());
  }
  const StageSettings s = RunningSearch(job, c.stage(), cur);
  const pb::CmaesState& es = c.cmaes();
  if (es.dim() != job.search().initial_size() || es.lambda() != s.params.lambda ||
      es.mu() != s.params.mu || es.active() != s.params.active) {
    return "its CMA-ES state does not belong to the config's stage";
  }
  if (es.generation() < 0 || GenerationsBefore(cur) + es.generation() != cur.generations() ||
      es.evaluations() != es.generation() * es.lambda() ||
      EvaluationsBefore(cur) + es.evaluations() != cur.evaluations() ||
      cur.evaluations() > StageFor(job, c.stage()).stop.max_evaluations + es.lambda()) {
    return fmt::format("generation {} / evaluations {} out of range", es.generation(),
                       es.evaluations());
  }
  try {
    Cmaes check(es);
  } catch (const std::exception& e) {
    return std::string("its CMA-ES state: ") + e.what();
  }
  return "";
}

// evaluations.csv (its text): the header, then rows with task ids 1, 2, ... up to csv_bytes,
// which ends where next_task_id - 1's row ends. An empty string, or what is wrong.
std::string CsvProblem(const pb::SweepCheckpoint& c, const std::string& csv) {
  const std::string header = CsvHeader(c.config());
  if (c.csv_bytes() < header.size() || c.csv_bytes() > csv.size()) {
    return fmt::format("csv_bytes {} is outside [{}, {}] (the header, the file's length)",
                       c.csv_bytes(), header.size(), csv.size());
  }
  if (csv.compare(0, header.size(), header) != 0) return "evaluations.csv has another header";
  const std::size_t task_id_column = static_cast<std::size_t>(
      std::count(header.begin(), header.begin() + static_cast<long>(header.find("task_id")), ','));
  if (csv[c.csv_bytes() - 1] != '\n') return "csv_bytes does not end a row";
  std::uint64_t expect = 1;
  for (std::size_t at = header.size(); at < c.csv_bytes(); ++expect) {
    const std::size_t end = csv.find('\n', at);
    // The task id's column, from the header (speed,kind,generation,index,scenario,task_id,...).
    std::size_t field = at;
    for (std::size_t i = 0; i < task_id_column && field < end; ++i)
      field = csv.find(',', field) + 1;
    const std::size_t comma = csv.find(',', field);
    if (field == 0 || field >= end || comma > end ||
        csv.compare(field, comma - field, std::to_string(expect)) != 0) {
      return fmt::format("evaluations.csv row {} does not carry task id {}", expect, expect);
    }
    at = end + 1;
  }
  if (c.next_task_id() != expect) {
    return fmt::format("next_task_id {} does not follow the {} evaluations before csv_bytes",
                       c.next_task_id(), expect - 1);
  }
  return "";
}

}  // namespace

std::string CheckpointBytes(const pb::SweepCheckpoint& state) {
  std::string b;
  if (!state.SerializeToString(&b)) throw std::runtime_error("cannot serialise the checkpoint");
  std::string out(reinterpret_cast<const char*>(kTagBodyBytes), 2);
  PutFixed64(&out, b.size());
  out.append(reinterpret_cast<const char*>(kTagBodyHash), 2);
  PutFixed64(&out, Fnv1a(b));
  return out + b;
}

// Parses checkpoint.pb's bytes; an empty string, or what is wrong.
std::string DecodeCheckpoint(const std::string& file, pb::SweepCheckpoint* out) {
  if (file.size() < kIntegrityBytes) {
    return fmt::format("{} bytes, shorter than its {}-byte integrity header", file.size(),
                       kIntegrityBytes);
  }
  if (file.compare(0, 2, reinterpret_cast<const char*>(kTagBodyBytes), 2) != 0 ||
      file.compare(10, 2, reinterpret_cast<const char*>(kTagBodyHash), 2) != 0) {
    return "no integrity header (not a checkpoint of this version, or damaged)";
  }
  const std::uint64_t length = GetFixed64(file, 2);
  const std::uint64_t hash = GetFixed64(file, 12);
  const std::string body = file.substr(kIntegrityBytes);
  if (body.size() != length) {
    return fmt::format(
        "{} bytes after the header where {} were written (truncated or appended "
        "to)",
        body.size(), length);
  }
  if (Fnv1a(body) != hash) return "checksum mismatch (damaged)";
  if (!out->ParseFromString(body)) return "does not parse as a SweepCheckpoint";
  return "";
}

pb::SweepCheckpoint LoadCheckpoint(const fs::path& dir) {
  const fs::path path = dir / kCheckpointFile;
  const auto check = [&](const std::string& what) {
    if (!what.empty()) {
      throw ConfigError("--resume: " + path.string() + ": " + what + "; nothing was changed");
    }
  };
  pb::SweepCheckpoint c;
  check(DecodeCheckpoint(ReadRunFile(path, wire::kMaxRunFileBytes), &c));
  const fs::path config_path = dir / kConfigFile;
  check(ConfigProblem(c.config(), ReadRunFile(config_path, wire::kMaxInputBytes), config_path));
  check(StagesProblem(c));
  check(SearchProblem(c));
  check(SelectionProblem(c));
  check(CsvProblem(c, ReadRunFile(dir / kEvaluationsFile, wire::kMaxRunFileBytes)));
  return c;
}

}  // namespace ramone::coordinator

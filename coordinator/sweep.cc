#include "coordinator/sweep.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <vector>

#include "control/gains.h"
#include "coordinator/cmaes.h"
#include "coordinator/durable_file.h"
#include "coordinator/job_config.h"
#include "coordinator/median.h"
#include "coordinator/robot_validation.h"
#include "coordinator/scenario.h"
#include "coordinator/search_space.h"
#include "coordinator/stop_criteria.h"
#include "proto/textproto.h"

namespace ramone::coordinator {
namespace {

namespace fs = std::filesystem;

constexpr const char* kCsv = "evaluations.csv";
constexpr const char* kCheckpoint = "checkpoint.pb";
constexpr const char* kResults = "results.json";

// Round-trip formatting of doubles (17 significant digits).
std::string Num(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return fmt::format("{:.17g}", v);
}

std::string JsonNum(double v) { return std::isfinite(v) ? fmt::format("{:.17g}", v) : "null"; }

std::string JsonString(const std::string& s) {
  std::string out = "\"";
  for (char ch : s) {
    if (ch == '"' || ch == '\\') {
      out += '\\';
      out += ch;
    } else if (static_cast<unsigned char>(ch) < 0x20) {
      out += fmt::format("\\u{:04x}", static_cast<int>(ch));
    } else {
      out += ch;
    }
  }
  return out + "\"";
}

constexpr const char* kConfig = "config.textproto";

// checkpoint.pb: two integrity fields first, then the body (a serialised SweepCheckpoint). They
// are SweepCheckpoint fields 30 and 31 on the wire (fixed64: the body's length and FNV-1a 64
// hash), so the whole file still parses as a SweepCheckpoint; the numbers are kept free in
// proto/ramone.proto for them.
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

namespace {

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

Eigen::VectorXd ToEigen(const google::protobuf::RepeatedField<double>& r) {
  Eigen::VectorXd v(r.size());
  for (int i = 0; i < r.size(); ++i) v[i] = r[i];
  return v;
}

std::string CsvHeader(const pb::JobConfig& c) {
  std::string h = "speed,kind,generation,index,scenario,task_id";
  if (c.objective() == pb::OBJECTIVE_EPISODE) {
    for (const control::GainField& f : control::kGainFields) h += fmt::format(",{}", f.name);
  } else {
    for (int i = 0; i < c.search().initial_size(); ++i) h += fmt::format(",x{}", i);
  }
  return h + ",cost,told_cost,cot,mean_speed,speed_error,fell,walking,steps,scuffs,error\n";
}

// One evaluation; `scenario` is the task's scenario index (empty for a nominal episode).
std::string CsvRow(double speed, const char* kind, std::int64_t generation, int index,
                   const pb::Task& task, const pb::Result& r, double told) {
  const std::string scenario =
      task.has_scenario() ? std::to_string(task.scenario().index()) : std::string();
  std::string row = fmt::format("{},{},{},{},{},{}", Num(speed), kind, generation, index,
                                scenario, task.task_id());
  for (double v : task.x()) row += fmt::format(",{}", Num(v));
  const pb::EpisodeResult& e = r.episode();
  const bool has_episode = r.has_episode();
  row += fmt::format(",{},{}", Num(r.cost()), Num(told));
  if (has_episode) {
    row += fmt::format(",{},{},{},{},{},{},{}", Num(e.cot()), Num(e.mean_speed()),
                       Num(e.speed_error()), e.fell() ? 1 : 0, e.walking() ? 1 : 0, e.steps(),
                       e.scuffs());
  } else {
    row += ",,,,,,,";
  }
  std::string err = r.error();
  std::replace(err.begin(), err.end(), ',', ';');
  std::replace(err.begin(), err.end(), '\n', ' ');
  return fmt::format("{},{}\n", row, err);
}

// A stage's best: a walking episode beats one that does not walk, then the lower cost wins.
bool Better(const pb::Result& r, double cost, const pb::Result& best) {
  const bool walks = r.has_episode() && r.episode().walking();
  const bool best_walks = best.has_episode() && best.episode().walking();
  if (walks != best_walks) return walks;
  return cost < best.cost();
}

void AppendCsv(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::app);
  out << text;
  out.flush();
  if (!out) throw std::runtime_error("cannot append to " + path.string());
}

// The JSON object of one episode outcome (nulls for analytic results).
std::string OutcomeJson(const pb::Result& r) {
  const pb::EpisodeResult& e = r.episode();
  if (!r.has_episode()) {
    return fmt::format(
        "{{\"cost\": {}, \"cot\": null, \"mean_speed\": null, \"speed_error\": null, "
        "\"fell\": null, \"walking\": null}}",
        JsonNum(r.cost()));
  }
  return fmt::format(
      "{{\"cost\": {}, \"cot\": {}, \"mean_speed\": {}, \"speed_error\": {}, \"fell\": {}, "
      "\"walking\": {}, \"steps\": {}, \"scuffs\": {}, \"fall_reason\": {}}}",
      JsonNum(r.cost()), JsonNum(e.cot()), JsonNum(e.mean_speed()), JsonNum(e.speed_error()),
      e.fell() ? "true" : "false", e.walking() ? "true" : "false", e.steps(), e.scuffs(),
      JsonString(e.fall_reason()));
}

pb::Result EpisodeAsResult(const pb::EpisodeResult& e) {
  pb::Result r;
  r.set_cost(e.cost());
  *r.mutable_episode() = e;
  return r;
}

std::string SummaryJson(const pb::ScenarioSummary& s) {
  const double n = std::max(1, s.scenarios());
  return fmt::format(
      "{{\"scenarios\": {}, \"walking\": {}, \"walking_fraction\": {}, \"falls\": {}, "
      "\"errors\": {}, \"cost_mean\": {}, \"cot_mean\": {}, \"cot_p90\": {}, "
      "\"abs_speed_error_mean\": {}, \"abs_speed_error_p90\": {}, \"scuffs\": {}, "
      "\"steps\": {}}}",
      s.scenarios(), s.walking(), JsonNum(s.walking() / n), s.falls(), s.errors(),
      JsonNum(s.cost_mean()), JsonNum(s.cot_mean()), JsonNum(s.cot_p90()),
      JsonNum(s.abs_speed_error_mean()), JsonNum(s.abs_speed_error_p90()), s.scuffs(), s.steps());
}

// The robust part of a stage's entry in results.json.
std::string RobustJson(const pb::StageResult& d) {
  const pb::Validation& v = d.validation();
  std::string sens = "[";
  for (int i = 0; i < v.sensitivity_size(); ++i) {
    const pb::SensitivityCase& c = v.sensitivity(i);
    sens += fmt::format(
        "{}{{\"gain\": \"{}\", \"scale\": {}, \"walking\": {}, \"fell\": {}, "
        "\"fall_time\": {}, \"cot\": {}}}",
        i ? ", " : "",
        c.gain() >= 0 && c.gain() < control::kGainCount
            ? control::kGainFields[static_cast<std::size_t>(c.gain())].name
            : "?",
        JsonNum(c.scale()), c.episode().walking() ? "true" : "false",
        c.episode().fell() ? "true" : "false", JsonNum(c.episode().fall_time()),
        JsonNum(c.episode().cot()));
  }
  sens += "]";
  return fmt::format(
      "{{\"best_generation\": {}, \"training\": {}, \"hand_training\": {}, "
      "\"validation_scenarios\": {}, \"validation\": {}, \"hand_validation\": {}, "
      "\"nominal_duration_s\": {}, \"nominal\": {}, \"hand_nominal\": {}, "
      "\"sensitivity\": {}}}",
      d.best_generation(), SummaryJson(d.best_training()),
      d.has_initial_training() ? SummaryJson(d.initial_training()) : std::string("null"),
      v.scenarios(), SummaryJson(v.best()), SummaryJson(v.hand()), JsonNum(v.duration_s()),
      OutcomeJson(EpisodeAsResult(v.best_nominal())),
      OutcomeJson(EpisodeAsResult(v.hand_nominal())), sens);
}

}  // namespace

Sweep::Sweep(const pb::JobConfig& resolved, fs::path out_dir, Evaluator* evaluator)
    : out_dir_(std::move(out_dir)), evaluator_(evaluator) {
  *state_.mutable_config() = resolved;
  state_.set_stage(0);
  state_.set_next_task_id(1);
  fs::create_directories(out_dir_);
  WriteFileDurably(out_dir_ / kConfig, ToTextproto(resolved));
  const std::string header = CsvHeader(resolved);
  WriteFileDurably(out_dir_ / kCsv, header);
  state_.set_csv_bytes(header.size());
}

Sweep::Sweep(const pb::SweepCheckpoint& checkpoint, fs::path out_dir, Evaluator* evaluator)
    : state_(checkpoint), out_dir_(std::move(out_dir)), evaluator_(evaluator) {
  // Drop rows written after the checkpoint; they will be evaluated again, identically.
  const fs::path csv = out_dir_ / kCsv;
  if (!fs::exists(csv) || fs::file_size(csv) < state_.csv_bytes()) {
    throw std::runtime_error("--resume: " + csv.string() +
                             " is missing or shorter than the checkpoint");
  }
  fs::resize_file(csv, state_.csv_bytes());
  evaluations_at_start_ = evaluations();
}

pb::SweepCheckpoint Sweep::LoadCheckpoint(const fs::path& dir) {
  const fs::path path = dir / kCheckpoint;
  const auto fail = [&](const std::string& what) {
    throw ConfigError("--resume: " + path.string() + ": " + what + "; nothing was changed");
  };
  std::string file;
  std::error_code ec;
  if (!fs::is_regular_file(path, ec) || !wire::ReadTextFile(path.string(), &file)) {
    throw ConfigError("--resume: cannot read " + path.string());
  }
  pb::SweepCheckpoint c;
  if (const std::string e = DecodeCheckpoint(file, &c); !e.empty()) fail(e);

  // The config: the run's config.textproto, and one that resolves to itself.
  const pb::JobConfig& job = c.config();
  std::string config_text;
  if (!wire::ReadTextFile((dir / kConfig).string(), &config_text)) {
    fail("the run's " + std::string(kConfig) + " is missing");
  }
  pb::JobConfig written;
  try {
    written = ParseJobConfig(config_text, (dir / kConfig).string());
  } catch (const ConfigError& e) {
    fail(e.what());
  }
  if (written.SerializeAsString() != job.SerializeAsString()) {
    fail(fmt::format("its config (job {}) is not the run's {} (job {})", job.job_id(), kConfig,
                     written.job_id()));
  }
  try {
    if (ResolveJobConfig(job, JobDefaults{}).SerializeAsString() != job.SerializeAsString()) {
      fail("its config is not a resolved config");
    }
  } catch (const ConfigError& e) {
    fail(std::string("its config: ") + e.what());
  }

  // Stages and the running stage's CMA-ES state.
  const int n_stages = job.speeds_size();
  const int n = job.search().initial_size();
  if (c.stage() < 0 || c.stage() > n_stages) {
    fail(fmt::format("stage {} is outside [0, {}]", c.stage(), n_stages));
  }
  if (c.done_size() != c.stage()) {
    fail(fmt::format("{} stages done at stage {}", c.done_size(), c.stage()));
  }
  for (int k = 0; k < c.done_size(); ++k) {
    if (c.done(k).speed() != job.speeds(k) || c.done(k).best_x_size() != n) {
      fail(fmt::format("done[{}] is not the stage of speed {}", k, job.speeds(k)));
    }
  }
  if (c.stage() == n_stages && (c.has_current() || c.cmaes().dim() != 0)) {
    fail("a finished run with a running stage");
  }
  if (c.has_current() && c.current().speed() != job.speeds(c.stage())) {
    fail(fmt::format("the running stage's speed {} is not speeds[{}]", c.current().speed(),
                     c.stage()));
  }
  if (c.cmaes().dim() != 0) {
    if (!c.has_current()) fail("a CMA-ES state without a running stage");
    const StageSettings s = StageFor(job, c.stage());
    const pb::CmaesState& es = c.cmaes();
    if (es.dim() != n || es.lambda() != s.params.lambda || es.mu() != s.params.mu ||
        es.active() != s.params.active) {
      fail("its CMA-ES state does not belong to the config's stage");
    }
    if (es.generation() < 0 || es.generation() != c.current().generations() ||
        es.evaluations() != es.generation() * es.lambda() ||
        c.current().evaluations() != es.evaluations() ||
        es.evaluations() > s.stop.max_evaluations + es.lambda()) {
      fail(fmt::format("generation {} / evaluations {} out of range", es.generation(),
                       es.evaluations()));
    }
    try {
      Cmaes check(es);
    } catch (const std::exception& e) {
      fail(std::string("its CMA-ES state: ") + e.what());
    }
  }

  // evaluations.csv: the header, then rows with task ids 1, 2, ... up to csv_bytes, which ends
  // where next_task_id - 1's row ends.
  std::string csv;
  if (!wire::ReadTextFile((dir / kCsv).string(), &csv))
    fail("the run's evaluations.csv is missing");
  const std::string header = CsvHeader(job);
  if (c.csv_bytes() < header.size() || c.csv_bytes() > csv.size()) {
    fail(fmt::format("csv_bytes {} is outside [{}, {}] (the header, the file's length)",
                     c.csv_bytes(), header.size(), csv.size()));
  }
  if (csv.compare(0, header.size(), header) != 0) fail("evaluations.csv has another header");
  const std::size_t task_id_column = static_cast<std::size_t>(
      std::count(header.begin(), header.begin() + static_cast<long>(header.find("task_id")), ','));
  if (csv[c.csv_bytes() - 1] != '\n') fail("csv_bytes does not end a row");
  std::uint64_t expect = 1;
  for (std::size_t at = header.size(); at < c.csv_bytes(); ++expect) {
    const std::size_t end = csv.find('\n', at);
    // The task id's column, from the header (speed,kind,generation,index,scenario,task_id,...).
    std::size_t field = at;
    for (std::size_t i = 0; i < task_id_column && field < end; ++i) field = csv.find(',', field) + 1;
    const std::size_t comma = csv.find(',', field);
    if (field == 0 || field >= end || comma > end ||
        csv.compare(field, comma - field, std::to_string(expect)) != 0) {
      fail(fmt::format("evaluations.csv row {} does not carry task id {}", expect, expect));
    }
    at = end + 1;
  }
  if (c.next_task_id() != expect) {
    fail(fmt::format("next_task_id {} does not follow the {} evaluations before csv_bytes",
                     c.next_task_id(), expect - 1));
  }
  return c;
}

pb::Task Sweep::MakeTask(const std::vector<double>& x, const pb::Scenario* scenario,
                         double duration_s) {
  pb::Task t;
  t.set_task_id(state_.next_task_id());
  state_.set_next_task_id(state_.next_task_id() + 1);
  t.set_job_id(state_.config().job_id());
  t.set_objective(state_.config().objective());
  for (double v : x) t.add_x(v);
  t.set_speed(state_.current().speed());
  if (state_.config().objective() == pb::OBJECTIVE_EPISODE) {
    *t.mutable_episode() = state_.config().episode();
    if (duration_s > 0) t.mutable_episode()->set_duration_s(duration_s);
    *t.mutable_model() = state_.config().model();
    t.set_gait_library(state_.config().gait_library());
  }
  if (scenario) *t.mutable_scenario() = *scenario;
  return t;
}

std::vector<pb::Scenario> Sweep::TrainingScenarios(std::int64_t generation) const {
  const pb::JobConfig& c = state_.config();
  return DrawScenarios(c.robustness(), c.seed(), state_.current().speed(), generation,
                       c.robustness().scenarios(), ScenarioStream::kTraining);
}

pb::Result Sweep::Aggregate(const std::vector<pb::Result>& results, std::size_t first,
                            std::size_t count, pb::ScenarioSummary* summary) const {
  const std::vector<pb::Result> part(results.begin() + static_cast<std::ptrdiff_t>(first),
                                     results.begin() + static_cast<std::ptrdiff_t>(first + count));
  *summary = Summarize(part);
  pb::Result r;
  r.set_job_id(state_.config().job_id());
  r.set_cost(summary->cost_mean());
  for (const auto& p : part) {
    if (!p.error().empty()) {
      r.set_error(p.error());
      break;
    }
  }
  return r;
}

void Sweep::StartStage() {
  const pb::JobConfig& c = state_.config();
  const int k = state_.stage();
  const StageSettings s = StageFor(c, k);
  const SearchSpace space(c.search());
  pb::StageResult* cur = state_.mutable_current();
  cur->Clear();
  cur->set_speed(s.speed);
  cur->set_seed(s.seed);

  // Start from the nearest finished speed's best, else from search.initial.
  const pb::StageResult* from = nullptr;
  for (const auto& d : state_.done()) {
    if (!from || std::abs(d.speed() - s.speed) < std::abs(from->speed() - s.speed)) from = &d;
  }
  if (from) {
    cur->mutable_start()->CopyFrom(from->best_x());
  } else {
    cur->mutable_start()->CopyFrom(c.search().initial());
  }
  spdlog::info(
      "speed {:.3g}: stage {}/{}, starting from {}", s.speed, k + 1, c.speeds_size(),
      from ? fmt::format("the best of {:.3g} m/s", from->speed()) : std::string("search.initial"));

  // The initial (hand-tuned) point and the stage's start point at this speed, in one batch; the
  // start is the stage's first best, so a stage never reports worse than where it began.
  const std::vector<double> x0(c.search().initial().begin(), c.search().initial().end());
  const std::vector<double> xs(cur->start().begin(), cur->start().end());
  std::vector<std::vector<double>> points;
  std::vector<const char*> kinds;
  if (c.evaluate_initial()) {
    points.push_back(x0);
    kinds.push_back("initial");
  }
  if (!c.evaluate_initial() || xs != x0) {
    points.push_back(xs);
    kinds.push_back("start");
  }
  if (c.has_robustness()) {
    StartRobustStage(points, kinds);
  } else {
    StartNominalStage(points, kinds);
  }
  Cmaes es(s.params, space.FromBox(space.ToSearch(ToEigen(cur->start()))), s.sigma0, s.seed);
  *state_.mutable_cmaes() = es.State();
}

void Sweep::StartRobustStage(const std::vector<std::vector<double>>& points,
                             const std::vector<const char*>& kinds) {
  // Each point over generation 0's training scenarios, the set the first candidates meet.
  const pb::JobConfig& c = state_.config();
  pb::StageResult* cur = state_.mutable_current();
  const double speed = cur->speed();
  const std::vector<pb::Scenario> scenarios = TrainingScenarios(0);
  const std::size_t m = scenarios.size();
  std::vector<pb::Task> tasks;
  for (const auto& x : points) {
    for (const auto& sc : scenarios) tasks.push_back(MakeTask(x, &sc));
  }
  const auto results = evaluator_->EvaluateBatch(tasks);
  if (results.size() != tasks.size()) throw std::runtime_error("evaluator returned a short batch");
  std::string rows;
  for (std::size_t i = 0; i < points.size(); ++i) {
    pb::ScenarioSummary summary;
    const pb::Result agg = Aggregate(results, i * m, m, &summary);
    for (std::size_t j = 0; j < m; ++j) {
      rows += CsvRow(speed, kinds[i], -1, static_cast<int>(i), tasks[i * m + j],
                     results[i * m + j], agg.cost());
    }
    spdlog::info("speed {:.3g}: {} point mean cost {:.6g}, walking {}/{}", speed, kinds[i],
                 agg.cost(), summary.walking(), summary.scenarios());
    if (c.evaluate_initial() && i == 0) *cur->mutable_initial_training() = summary;
    if (i + 1 == points.size()) {
      *cur->mutable_best() = agg;
      *cur->mutable_best_training() = summary;
    }
  }
  AppendCsv(out_dir_ / kCsv, rows);
  state_.set_csv_bytes(fs::file_size(out_dir_ / kCsv));
  cur->mutable_best_x()->CopyFrom(cur->start());
  cur->set_best_generation(-1);
  cur->set_best_scenario_set(0);
  if (!cur->best().error().empty() || std::isnan(cur->best().cost())) {
    cur->mutable_best()->set_cost(std::numeric_limits<double>::infinity());
  }
}

void Sweep::StartNominalStage(const std::vector<std::vector<double>>& points,
                              const std::vector<const char*>& kinds) {
  const pb::JobConfig& c = state_.config();
  pb::StageResult* cur = state_.mutable_current();
  struct {
    double speed;
  } s{cur->speed()};
  std::vector<pb::Task> tasks;
  for (const auto& x : points) tasks.push_back(MakeTask(x));
  const auto results = evaluator_->EvaluateBatch(tasks);
  if (results.size() != tasks.size()) throw std::runtime_error("evaluator returned a short batch");
  std::string rows;
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    rows +=
        CsvRow(s.speed, kinds[i], -1, static_cast<int>(i), tasks[i], results[i], results[i].cost());
    const pb::Result& r = results[i];
    spdlog::info("speed {:.3g}: {} point cost {:.6g}{}", s.speed, kinds[i], r.cost(),
                 r.has_episode()
                     ? fmt::format(" (walking {}, fell {}, speed {:.3f})", r.episode().walking(),
                                   r.episode().fell(), r.episode().mean_speed())
                     : std::string());
  }
  AppendCsv(out_dir_ / kCsv, rows);
  state_.set_csv_bytes(fs::file_size(out_dir_ / kCsv));
  if (c.evaluate_initial()) *cur->mutable_initial() = results.front();
  *cur->mutable_best() = results.back();
  cur->mutable_best_x()->CopyFrom(cur->start());
  if (!cur->best().error().empty() || std::isnan(cur->best().cost())) {
    cur->mutable_best()->set_cost(std::numeric_limits<double>::infinity());
  }
}

bool Sweep::RunGeneration() {
  const pb::JobConfig& c = state_.config();
  const StageSettings s = StageFor(c, state_.stage());
  const SearchSpace space(c.search());
  Cmaes es(state_.cmaes());
  const auto t0 = std::chrono::steady_clock::now();

  // Ask, evaluate at the point mapped into the box, tell (with the bound penalty if any). Under
  // robust evaluation each candidate is M tasks, one per scenario of this generation's set,
  // and its result is their aggregate (the mean cost).
  const bool robust = c.has_robustness();
  const std::int64_t generation = es.generation();
  const std::vector<Candidate> candidates = es.Ask();
  const std::vector<pb::Scenario> scenarios =
      robust ? TrainingScenarios(generation) : std::vector<pb::Scenario>{};
  const std::size_t m = robust ? scenarios.size() : 1;
  std::vector<pb::Task> tasks;
  for (const auto& cand : candidates) {
    const Eigen::VectorXd k = space.ToNatural(cand.x);
    const std::vector<double> x(k.data(), k.data() + k.size());
    if (robust) {
      for (const auto& sc : scenarios) tasks.push_back(MakeTask(x, &sc));
    } else {
      tasks.push_back(MakeTask(x));
    }
  }
  // The incumbent best again on this generation's set (unless it was measured on it), so
  // that the stage's best is chosen on common scenarios, not on a lucky set.
  const bool incumbent = robust && state_.current().best_scenario_set() != generation;
  if (incumbent) {
    const std::vector<double> x(state_.current().best_x().begin(),
                                state_.current().best_x().end());
    for (const auto& sc : scenarios) tasks.push_back(MakeTask(x, &sc));
  }
  const std::vector<pb::Result> results = evaluator_->EvaluateBatch(tasks);
  if (results.size() != tasks.size()) throw std::runtime_error("evaluator returned a short batch");

  pb::StageResult* cur = state_.mutable_current();
  std::string rows;
  std::vector<double> costs;
  int falls = 0, errors = 0, walking = 0;
  std::string first_error;
  if (incumbent) {
    const std::size_t first = candidates.size() * m;
    pb::ScenarioSummary summary;
    const pb::Result agg = Aggregate(results, first, m, &summary);
    *cur->mutable_best() = agg;
    *cur->mutable_best_training() = summary;
    cur->set_best_scenario_set(generation);
  }
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    if (robust) {
      pb::ScenarioSummary summary;
      const pb::Result agg = Aggregate(results, i * m, m, &summary);
      falls += summary.falls();
      walking += summary.walking();
      errors += summary.errors();
      for (std::size_t j = 0; j < m && first_error.empty(); ++j) {
        first_error = results[i * m + j].error();
      }
      const double cost = agg.cost();
      const double told = cost + space.Penalty(candidates[i].x);
      costs.push_back(cost);
      for (std::size_t j = 0; j < m; ++j) {
        rows += CsvRow(s.speed, "cma", candidates[i].generation, candidates[i].index,
                       tasks[i * m + j], results[i * m + j], told);
      }
      if (BetterSummary(summary, cur->best_training())) {
        *cur->mutable_best() = agg;
        *cur->mutable_best_training() = summary;
        cur->mutable_best_x()->CopyFrom(tasks[i * m].x());
        cur->set_best_generation(generation);
        cur->set_best_scenario_set(generation);
      }
      es.Tell(candidates[i].generation, candidates[i].index, told);
      continue;
    }
    const pb::Result& r = results[i];
    double cost = r.cost();
    if (!r.error().empty() || std::isnan(cost)) {
      if (errors == 0) first_error = r.error().empty() ? "cost NaN" : r.error();
      ++errors;
      cost = std::numeric_limits<double>::infinity();
    }
    if (r.has_episode() && r.episode().fell()) ++falls;
    const double told = cost + space.Penalty(candidates[i].x);
    costs.push_back(cost);
    rows +=
        CsvRow(s.speed, "cma", candidates[i].generation, candidates[i].index, tasks[i], r, told);
    if (Better(r, cost, cur->best())) {
      *cur->mutable_best() = r;
      cur->mutable_best_x()->CopyFrom(tasks[i].x());
    }
    es.Tell(candidates[i].generation, candidates[i].index, told);
  }
  if (incumbent) {
    for (std::size_t j = 0; j < m; ++j) {
      const std::size_t at = candidates.size() * m + j;
      rows += CsvRow(s.speed, "incumbent", generation, 0, tasks[at], results[at],
                     results[at].cost());
    }
  }
  AppendCsv(out_dir_ / kCsv, rows);
  state_.set_csv_bytes(fs::file_size(out_dir_ / kCsv));
  cur->set_evaluations(cur->evaluations() + static_cast<std::int64_t>(candidates.size()));
  cur->set_generations(es.generation());

  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  spdlog::info(
      "stage {}/{} speed {:.3g} gen {:4d}: best {:.6g} median {:.6g} (stage best {:.6g}{}) sigma "
      "{:.4g} falls {}/{}{}{} | {:.1f} episodes/s | {}",
      state_.stage() + 1, c.speeds_size(), s.speed, es.generation() - 1,
      *std::min_element(costs.begin(), costs.end()), Median(costs), cur->best().cost(),
      robust ? fmt::format(", walking {}/{}", cur->best_training().walking(),
                           cur->best_training().scenarios())
             : std::string(),
      es.sigma(), falls, candidates.size() * m, robust ? fmt::format(" walking {}", walking) : "",
      errors ? fmt::format(" errors {}", errors) : std::string(),
      static_cast<double>(tasks.size()) / std::max(seconds, 1e-9), ProgressLine());
  if (errors) {
    spdlog::warn("speed {:.3g}: {} evaluations came back with an error, e.g. {}", s.speed, errors,
                 first_error);
  }
  // Nothing of this stage has succeeded (its best is still an error): the job cannot run.
  if (!cur->best().error().empty() && errors == static_cast<int>(candidates.size() * m)) {
    throw std::runtime_error(fmt::format(
        "speed {:.3g}: every evaluation of this stage came back with an error ({} so far), "
        "e.g. \"{}\"; stopping (results.json holds only the stages before it)",
        s.speed, cur->evaluations(), first_error));
  }

  *state_.mutable_cmaes() = es.State();
  const auto stop = CheckStop(s.stop, es);
  if (!stop) return false;
  cur->set_stop_name(stop->name);
  cur->set_stop_reason(stop->reason);
  spdlog::info("speed {:.3g}: stopped by {} ({}) after {} evaluations, best cost {:.6g}", s.speed,
               stop->name, stop->reason, cur->evaluations(), cur->best().cost());
  return true;
}

void Sweep::CheckStopFlag() {
  if (stop_ == nullptr || stop_->load() == 0) return;
  WriteCheckpoint(true);  // between generations the state is whole
  throw Interrupted(stop_->load());
}

std::int64_t Sweep::evaluations() const {
  std::int64_t n = state_.has_current() ? state_.current().evaluations() : 0;
  for (const auto& d : state_.done()) n += d.evaluations();
  return n;
}

std::int64_t Sweep::budget() const {
  const pb::JobConfig& c = state_.config();
  std::int64_t total = 0;
  for (int k = 0; k < c.speeds_size(); ++k) {
    if (k < state_.done_size()) {
      total += state_.done(k).evaluations();
      continue;
    }
    const StageSettings s = StageFor(c, k);
    const std::int64_t lambda = s.params.lambda;
    std::int64_t generations = (s.stop.max_evaluations + lambda - 1) / lambda;
    if (s.stop.max_generations > 0) generations = std::min(generations, s.stop.max_generations);
    total += generations * lambda;
  }
  return total;
}

// "evaluations 120/16080, at most 1h02m left at this rate"
std::string Sweep::ProgressLine() const {
  const std::int64_t done = evaluations(), total = budget();
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
  const std::int64_t here = done - evaluations_at_start_;
  std::string left = "time left unknown";
  if (here > 0 && seconds > 0) {
    const double s = static_cast<double>(total - done) * seconds / static_cast<double>(here);
    const auto whole = static_cast<std::int64_t>(s + 0.5);
    left = whole >= 3600 ? fmt::format("at most {}h{:02d}m left", whole / 3600, whole % 3600 / 60)
           : whole >= 60 ? fmt::format("at most {}m{:02d}s left", whole / 60, whole % 60)
                         : fmt::format("at most {}s left", whole);
  }
  return fmt::format("evaluations {}/{}, {}", done, total, left);
}

void Sweep::Validate() {
  const pb::JobConfig& c = state_.config();
  const pb::RobustnessConfig& rc = c.robustness();
  pb::StageResult* cur = state_.mutable_current();
  const double speed = cur->speed();
  const std::vector<pb::Scenario> scenarios = DrawScenarios(
      rc, c.seed(), speed, 0, rc.validation_scenarios(), ScenarioStream::kValidation);
  const std::vector<double> best(cur->best_x().begin(), cur->best_x().end());
  const std::vector<double> hand(c.search().initial().begin(), c.search().initial().end());
  const double long_s = rc.validation_duration_s();

  // One batch: best and hand on the held-out set, their nominal long and job-length episodes,
  // then each gain of the best alone x (1 -+ step) in the nominal long episode.
  struct Entry {
    const char* kind;
    int index;
  };
  std::vector<pb::Task> tasks;
  std::vector<Entry> entries;
  for (int who = 0; who < 2; ++who) {
    for (const auto& sc : scenarios) {
      tasks.push_back(MakeTask(who == 0 ? best : hand, &sc));
      entries.push_back({"validation", who});
    }
  }
  for (int who = 0; who < 2; ++who) {
    tasks.push_back(MakeTask(who == 0 ? best : hand, nullptr, long_s));
    entries.push_back({"nominal", who});
  }
  for (int who = 0; who < 2; ++who) {
    tasks.push_back(MakeTask(who == 0 ? best : hand));
    entries.push_back({"episode", who});
  }
  std::vector<std::pair<int, double>> cases;
  if (rc.sensitivity()) {
    for (int g = 0; g < static_cast<int>(best.size()); ++g) {
      for (double scale : {1.0 - rc.sensitivity_step(), 1.0 + rc.sensitivity_step()}) {
        std::vector<double> x = best;
        x[g] *= scale;
        tasks.push_back(MakeTask(x, nullptr, long_s));
        entries.push_back({"sensitivity", static_cast<int>(cases.size())});
        cases.emplace_back(g, scale);
      }
    }
  }
  spdlog::info("speed {:.3g}: validating the best and the hand-tuned gains ({} episodes)", speed,
               tasks.size());
  const std::vector<pb::Result> results = evaluator_->EvaluateBatch(tasks);
  if (results.size() != tasks.size()) throw std::runtime_error("evaluator returned a short batch");
  std::string rows;
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    rows += CsvRow(speed, entries[i].kind, -1, entries[i].index, tasks[i], results[i],
                   results[i].cost());
  }
  AppendCsv(out_dir_ / kCsv, rows);
  state_.set_csv_bytes(fs::file_size(out_dir_ / kCsv));

  const std::size_t v = scenarios.size();
  pb::Validation* val = cur->mutable_validation();
  val->Clear();
  val->set_scenarios(static_cast<int>(v));
  val->set_duration_s(long_s);
  *val->mutable_best() = Summarize({results.begin(), results.begin() + static_cast<long>(v)});
  *val->mutable_hand() =
      Summarize({results.begin() + static_cast<long>(v), results.begin() + static_cast<long>(2 * v)});
  std::size_t at = 2 * v;
  *val->mutable_best_nominal() = results[at++].episode();
  *val->mutable_hand_nominal() = results[at++].episode();
  *val->mutable_best_episode() = results[at++].episode();
  *val->mutable_hand_episode() = results[at++].episode();
  int sens_walk = 0;
  for (const auto& [g, scale] : cases) {
    pb::SensitivityCase* sc = val->add_sensitivity();
    sc->set_gain(g);
    sc->set_scale(scale);
    *sc->mutable_episode() = results[at++].episode();
    sens_walk += sc->episode().walking() ? 1 : 0;
  }
  spdlog::info(
      "speed {:.3g}: validation walking best {}/{} hand {}/{}; {:.0f} s nominal best {} hand {}; "
      "+-{:.0f} % gains walking {}/{}",
      speed, val->best().walking(), v, val->hand().walking(), v, long_s,
      val->best_nominal().walking() ? "walks" : "does not walk",
      val->hand_nominal().walking() ? "walks" : "does not walk", 100 * rc.sensitivity_step(),
      sens_walk, cases.size());
}

pb::SweepCheckpoint Sweep::Run() {
  while (state_.stage() < state_.config().speeds_size()) {
    CheckStopFlag();
    if (!state_.has_current() || state_.cmaes().dim() == 0) {
      StartStage();
      WriteCheckpoint(false);
      CheckStopFlag();
    }
    if (RunGeneration()) {
      if (state_.config().has_robustness()) Validate();
      *state_.add_done() = state_.current();
      state_.clear_current();
      state_.clear_cmaes();
      state_.set_stage(state_.stage() + 1);
      WriteResults();
      WriteCheckpoint(true);
    } else {
      WriteCheckpoint(false);
    }
  }
  while (state_.config().has_robot_validation() && state_.robot_size() < state_.done_size()) {
    CheckStopFlag();
    ValidateOnRobot();
    WriteResults();
    WriteCheckpoint(true);
  }
  WriteResults();
  return state_;
}

void Sweep::ValidateOnRobot() {
  const pb::JobConfig& c = state_.config();
  const pb::RobotValidationConfig& rv = c.robot_validation();
  const pb::StageResult& d = state_.done(state_.robot_size());
  const double speed = d.speed();
  const std::vector<double> gains(d.best_x().begin(), d.best_x().end());
  pb::RobotStageResult out;
  out.set_speed(speed);
  for (double g : gains) out.add_gains(g);
  const auto next_id = [&] {
    const std::uint64_t id = state_.next_task_id();
    state_.set_next_task_id(id + 1);
    return id;
  };
  const auto record = [&](const char* kind, const std::vector<pb::Task>& tasks,
                          const std::vector<pb::Result>& results) {
    if (results.size() != tasks.size()) throw std::runtime_error("evaluator returned a short batch");
    std::string rows;
    for (std::size_t i = 0; i < tasks.size(); ++i) {
      rows += CsvRow(speed, kind, -1, static_cast<int>(i), tasks[i], results[i], results[i].cost());
    }
    AppendCsv(out_dir_ / kCsv, rows);
    state_.set_csv_bytes(fs::file_size(out_dir_ / kCsv));
  };

  // 1. The sim-gate: exactly the robot's episode, in simulation.
  std::vector<pb::Scenario> scenarios;
  if (rv.gate_scenarios() > 0) {
    scenarios = DrawScenarios(c.robustness(), c.seed(), speed, 0, rv.gate_scenarios(),
                              ScenarioStream::kValidation);
  }
  std::vector<pb::Task> tasks{RobotStageTask(c, next_id(), speed, gains, nullptr, nullptr)};
  for (const pb::Scenario& sc : scenarios) {
    tasks.push_back(RobotStageTask(c, next_id(), speed, gains, &sc, nullptr));
  }
  spdlog::info("robot stage, speed {:.3g}: sim-gate, {} standing-start episodes in simulation",
               speed, tasks.size());
  std::vector<pb::Result> results = evaluator_->EvaluateBatch(tasks);
  record("gate", tasks, results);
  *out.mutable_sim_nominal() = results[0].episode();
  *out.mutable_gate_scenarios() = Summarize({results.begin() + 1, results.end()});
  *out.mutable_gate() = DecideSimGate(rv, speed, gains, out.sim_nominal(), out.gate_scenarios());
  spdlog::info("robot stage, speed {:.3g}: sim-gate {}: {}", speed,
               out.gate().passed() ? "passed" : "not passed", out.gate().evidence());

  // 2. The robot's trials, only for gains that passed.
  if (!out.gate().passed()) {
    out.set_skipped("the sim-gate was not passed: " + out.gate().evidence());
  } else {
    tasks.clear();
    for (int i = 0; i < rv.trials(); ++i) {
      tasks.push_back(RobotStageTask(c, next_id(), speed, gains, nullptr, &out.gate()));
    }
    spdlog::info("robot stage, speed {:.3g}: {} trials on the robot", speed, tasks.size());
    results = evaluator_->EvaluateBatch(tasks);
    record("robot", tasks, results);
    SummarizeTrials(results, &out);
    spdlog::info(
        "robot stage, speed {:.3g}: {}/{} trials walking; CoT robot {:.4g} vs sim {:.4g}, speed "
        "error robot {:+.3f} vs sim {:+.3f} m/s",
        speed, out.trials_walking(), out.trials_size(), out.robot_cot_mean(),
        out.sim_nominal().cot(), out.robot_speed_error_mean(), out.sim_nominal().speed_error());
  }
  *state_.add_robot() = out;
}

void Sweep::WriteCheckpoint(bool now) {
  const auto t = std::chrono::steady_clock::now();
  // Three fsyncs each: at most once a checkpoint period, except when asked for one now.
  if (!now && t - last_checkpoint_ < checkpoint_period_) return;
  last_checkpoint_ = t;
  // The rows the checkpoint counts reach the disk before the checkpoint does.
  SyncFile(out_dir_ / kCsv);
  WriteFileDurably(out_dir_ / kCheckpoint, CheckpointBytes(state_));
}

void Sweep::WriteResults() const { WriteFileDurably(out_dir_ / kResults, ResultsJson(state_)); }

std::string ResultsJson(const pb::SweepCheckpoint& state) {
  const pb::JobConfig& c = state.config();
  const bool episode = c.objective() == pb::OBJECTIVE_EPISODE;
  // Sorted by speed for the tables; each entry says how it was found.
  std::vector<const pb::StageResult*> done;
  for (const auto& d : state.done()) done.push_back(&d);
  std::sort(done.begin(), done.end(), [](auto* a, auto* b) { return a->speed() < b->speed(); });
  std::string out =
      fmt::format("{{\"job_id\": {}, \"objective\": {}, \"seed\": {}, \"speeds\": [",
                  JsonString(c.job_id()), JsonString(pb::Objective_Name(c.objective())), c.seed());
  for (std::size_t i = 0; i < done.size(); ++i) {
    const pb::StageResult& d = *done[i];
    std::string gains;
    if (episode && d.best_x_size() == control::kGainCount) {
      gains = "{";
      for (int j = 0; j < control::kGainCount; ++j) {
        gains += fmt::format("{}\"{}\": {}", j ? ", " : "",
                             control::kGainFields[static_cast<std::size_t>(j)].name,
                             JsonNum(d.best_x(j)));
      }
      gains += "}";
    } else {
      gains = "[";
      for (int j = 0; j < d.best_x_size(); ++j)
        gains += fmt::format("{}{}", j ? ", " : "", JsonNum(d.best_x(j)));
      gains += "]";
    }
    // Robust stages: the figures of the nominal episode of the job's length (validation), the
    // cost the mean over the best's training scenarios.
    const bool robust = d.has_validation();
    pb::Result b = d.best();
    if (robust) *b.mutable_episode() = d.validation().best_episode();
    const pb::EpisodeResult& e = b.episode();
    const auto field = [&](double v) { return b.has_episode() ? JsonNum(v) : std::string("null"); };
    const auto flag = [&](bool v) {
      return b.has_episode() ? std::string(v ? "true" : "false") : "null";
    };
    out += fmt::format(
        "{}\n  {{\"speed\": {}, \"gains\": {}, \"cost\": {}, \"cot\": {}, \"mean_speed\": {}, "
        "\"speed_error\": {}, \"fell\": {}, \"walking\": {}, \"evaluations\": {}, "
        "\"generations\": {}, \"stop\": {}, \"stop_reason\": {}, \"hand_tuned\": {}{}}}",
        i ? "," : "", JsonNum(d.speed()), gains, JsonNum(b.cost()), field(e.cot()),
        field(e.mean_speed()), field(e.speed_error()), flag(e.fell()), flag(e.walking()),
        d.evaluations(), d.generations(), JsonString(d.stop_name()), JsonString(d.stop_reason()),
        robust ? OutcomeJson(EpisodeAsResult(d.validation().hand_episode()))
        : d.has_initial() ? OutcomeJson(d.initial())
                          : std::string("null"),
        robust ? ", \"robust\": " + RobustJson(d) : std::string());
  }
  out += "\n]";
  if (c.has_robot_validation()) {
    out += ", \"robot\": [";
    for (int i = 0; i < state.robot_size(); ++i) {
      out += fmt::format("{}\n  {}", i ? "," : "", RobotStageJson(state.robot(i)));
    }
    out += "\n]";
  }
  return out + "}\n";
}

}  // namespace ramone::coordinator

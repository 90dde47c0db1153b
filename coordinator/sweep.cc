#include "coordinator/sweep.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <vector>

#include "coordinator/cmaes.h"
#include "coordinator/job_config.h"
#include "coordinator/search_space.h"
#include "coordinator/stop_criteria.h"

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

void WriteFileAtomically(const fs::path& path, const std::string& bytes) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << bytes;
    out.flush();
    if (!out) throw std::runtime_error("cannot write " + tmp.string());
  }
  fs::rename(tmp, path);
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t k = v.size();
  return k % 2 ? v[k / 2] : 0.5 * (v[k / 2 - 1] + v[k / 2]);
}

Eigen::VectorXd ToEigen(const google::protobuf::RepeatedField<double>& r) {
  Eigen::VectorXd v(r.size());
  for (int i = 0; i < r.size(); ++i) v[i] = r[i];
  return v;
}

std::string CsvHeader(const pb::JobConfig& c) {
  std::string h = "speed,kind,generation,index,task_id";
  if (c.objective() == pb::OBJECTIVE_EPISODE) {
    h += ",k_fc,k_fp,k_hip,k_knee";
  } else {
    for (int i = 0; i < c.search().initial_size(); ++i) h += fmt::format(",x{}", i);
  }
  return h + ",cost,told_cost,cot,mean_speed,speed_error,fell,walking,steps,error\n";
}

std::string CsvRow(double speed, const char* kind, std::int64_t generation, int index,
                   const pb::Task& task, const pb::Result& r, double told) {
  std::string row =
      fmt::format("{},{},{},{},{}", Num(speed), kind, generation, index, task.task_id());
  for (double v : task.x()) row += fmt::format(",{}", Num(v));
  const pb::EpisodeResult& e = r.episode();
  const bool has_episode = r.has_episode();
  row += fmt::format(",{},{}", Num(r.cost()), Num(told));
  if (has_episode) {
    row += fmt::format(",{},{},{},{},{},{}", Num(e.cot()), Num(e.mean_speed()),
                       Num(e.speed_error()), e.fell() ? 1 : 0, e.walking() ? 1 : 0, e.steps());
  } else {
    row += ",,,,,,";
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
      "\"walking\": {}, \"steps\": {}, \"fall_reason\": {}}}",
      JsonNum(r.cost()), JsonNum(e.cot()), JsonNum(e.mean_speed()), JsonNum(e.speed_error()),
      e.fell() ? "true" : "false", e.walking() ? "true" : "false", e.steps(),
      JsonString(e.fall_reason()));
}

}  // namespace

Sweep::Sweep(const pb::JobConfig& resolved, fs::path out_dir, Evaluator* evaluator)
    : out_dir_(std::move(out_dir)), evaluator_(evaluator) {
  *state_.mutable_config() = resolved;
  state_.set_stage(0);
  state_.set_next_task_id(1);
  fs::create_directories(out_dir_);
  const std::string header = CsvHeader(resolved);
  WriteFileAtomically(out_dir_ / kCsv, header);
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
}

pb::SweepCheckpoint Sweep::LoadCheckpoint(const fs::path& dir) {
  std::ifstream in(dir / kCheckpoint, std::ios::binary);
  pb::SweepCheckpoint c;
  if (!in || !c.ParseFromIstream(&in)) {
    throw std::runtime_error("--resume: cannot read " + (dir / kCheckpoint).string());
  }
  return c;
}

pb::Task Sweep::MakeTask(const std::vector<double>& x) {
  pb::Task t;
  t.set_task_id(state_.next_task_id());
  state_.set_next_task_id(state_.next_task_id() + 1);
  t.set_job_id(state_.config().job_id());
  t.set_objective(state_.config().objective());
  for (double v : x) t.add_x(v);
  t.set_speed(state_.current().speed());
  if (state_.config().objective() == pb::OBJECTIVE_EPISODE) {
    *t.mutable_episode() = state_.config().episode();
    *t.mutable_model() = state_.config().model();
  }
  return t;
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
  std::vector<pb::Task> tasks;
  std::vector<const char*> kinds;
  if (c.evaluate_initial()) {
    tasks.push_back(MakeTask(x0));
    kinds.push_back("initial");
  }
  if (!c.evaluate_initial() || xs != x0) {
    tasks.push_back(MakeTask(xs));
    kinds.push_back("start");
  }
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
  Cmaes es(s.params, space.ToSearch(ToEigen(cur->start())), s.sigma0, s.seed);
  *state_.mutable_cmaes() = es.State();
}

bool Sweep::RunGeneration() {
  const pb::JobConfig& c = state_.config();
  const StageSettings s = StageFor(c, state_.stage());
  const SearchSpace space(c.search());
  Cmaes es(state_.cmaes());
  const auto t0 = std::chrono::steady_clock::now();

  // Ask, evaluate at the box projection, tell with the bound penalty.
  const std::vector<Candidate> candidates = es.Ask();
  std::vector<pb::Task> tasks;
  for (const auto& cand : candidates) {
    const Eigen::VectorXd k = space.ToNatural(cand.x);
    tasks.push_back(MakeTask(std::vector<double>(k.data(), k.data() + k.size())));
  }
  const std::vector<pb::Result> results = evaluator_->EvaluateBatch(tasks);
  if (results.size() != tasks.size()) throw std::runtime_error("evaluator returned a short batch");

  pb::StageResult* cur = state_.mutable_current();
  std::string rows;
  std::vector<double> costs;
  int falls = 0, errors = 0;
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    const pb::Result& r = results[i];
    double cost = r.cost();
    if (!r.error().empty() || std::isnan(cost)) {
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
  AppendCsv(out_dir_ / kCsv, rows);
  state_.set_csv_bytes(fs::file_size(out_dir_ / kCsv));
  cur->set_evaluations(cur->evaluations() + static_cast<std::int64_t>(candidates.size()));
  cur->set_generations(es.generation());

  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  spdlog::info(
      "speed {:.3g} gen {:4d}: best {:.6g} median {:.6g} (stage best {:.6g}) sigma {:.4g} "
      "falls {}/{}{} | {:.1f} evals/s",
      s.speed, es.generation() - 1, *std::min_element(costs.begin(), costs.end()), Median(costs),
      cur->best().cost(), es.sigma(), falls, costs.size(),
      errors ? fmt::format(" errors {}", errors) : std::string(),
      static_cast<double>(costs.size()) / std::max(seconds, 1e-9));
  if (errors) spdlog::warn("speed {:.3g}: {} evaluations came back with an error", s.speed, errors);

  *state_.mutable_cmaes() = es.State();
  const auto stop = CheckStop(s.stop, es);
  if (!stop) return false;
  cur->set_stop_name(stop->name);
  cur->set_stop_reason(stop->reason);
  spdlog::info("speed {:.3g}: stopped by {} ({}) after {} evaluations, best cost {:.6g}", s.speed,
               stop->name, stop->reason, cur->evaluations(), cur->best().cost());
  return true;
}

pb::SweepCheckpoint Sweep::Run() {
  while (state_.stage() < state_.config().speeds_size()) {
    if (!state_.has_current() || state_.cmaes().dim() == 0) {
      StartStage();
      WriteCheckpoint();
    }
    if (RunGeneration()) {
      *state_.add_done() = state_.current();
      state_.clear_current();
      state_.clear_cmaes();
      state_.set_stage(state_.stage() + 1);
      WriteResults();
    }
    WriteCheckpoint();
  }
  WriteResults();
  return state_;
}

void Sweep::WriteCheckpoint() {
  std::string bytes;
  if (!state_.SerializeToString(&bytes))
    throw std::runtime_error("cannot serialise the checkpoint");
  WriteFileAtomically(out_dir_ / kCheckpoint, bytes);
}

void Sweep::WriteResults() const { WriteFileAtomically(out_dir_ / kResults, ResultsJson(state_)); }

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
    if (episode && d.best_x_size() == 4) {
      gains = fmt::format("{{\"k_fc\": {}, \"k_fp\": {}, \"k_hip\": {}, \"k_knee\": {}}}",
                          JsonNum(d.best_x(0)), JsonNum(d.best_x(1)), JsonNum(d.best_x(2)),
                          JsonNum(d.best_x(3)));
    } else {
      gains = "[";
      for (int j = 0; j < d.best_x_size(); ++j)
        gains += fmt::format("{}{}", j ? ", " : "", JsonNum(d.best_x(j)));
      gains += "]";
    }
    const pb::Result& b = d.best();
    const pb::EpisodeResult& e = b.episode();
    const auto field = [&](double v) { return b.has_episode() ? JsonNum(v) : std::string("null"); };
    const auto flag = [&](bool v) {
      return b.has_episode() ? std::string(v ? "true" : "false") : "null";
    };
    out += fmt::format(
        "{}\n  {{\"speed\": {}, \"gains\": {}, \"cost\": {}, \"cot\": {}, \"mean_speed\": {}, "
        "\"speed_error\": {}, \"fell\": {}, \"walking\": {}, \"evaluations\": {}, "
        "\"generations\": {}, \"stop\": {}, \"stop_reason\": {}, \"hand_tuned\": {}}}",
        i ? "," : "", JsonNum(d.speed()), gains, JsonNum(b.cost()), field(e.cot()),
        field(e.mean_speed()), field(e.speed_error()), flag(e.fell()), flag(e.walking()),
        d.evaluations(), d.generations(), JsonString(d.stop_name()), JsonString(d.stop_reason()),
        d.has_initial() ? OutcomeJson(d.initial()) : std::string("null"));
  }
  return out + "\n]}\n";
}

}  // namespace ramone::coordinator

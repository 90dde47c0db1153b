// ramone-coordinator: runs a job config's CMA-ES speed sweep and writes its results.
//
//   ramone-coordinator --config FILE --out DIR [--local-threads N] [--resume DIR]
//                      [--spawn-workers N] [--min-workers N] [--domain D] [--task-timeout S]
//                      [--tasks-per-slot K]
//
// Evaluates in-process (--local-threads) unless --spawn-workers or --min-workers asks for
// workers over DDS; then deploy/cyclonedds/loopback.xml is the DDS config when CYCLONEDDS_URI
// is unset.
//
// Exit codes: 0 done, 2 bad command line or config (the message names the field), 1 failure.
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include "control/cost.h"
#include "control/hzd_controller.h"
#include "coordinator/backend_factory.h"
#include "coordinator/dds_evaluator.h"
#include "coordinator/job_config.h"
#include "coordinator/local_evaluator.h"
#include "coordinator/sweep.h"
#include "coordinator/worker_spawner.h"
#include "proto/dds_config.h"
#include "sim/model_params.h"

namespace {

namespace fs = std::filesystem;
using namespace ramone;

constexpr int kBadInput = 2;

struct Options {
  std::string config;
  std::string out;
  std::string resume;
  int local_threads = 0;  // 0: one per core
  // Workers over DDS.
  int spawn_workers = 0;     // local ramone-worker processes started (and stopped) here
  int min_workers = 0;       // 0: --spawn-workers, or no DDS at all
  int domain = 0;            // DDS domain id
  double task_timeout = 30;  // s, an unanswered task is assigned again after this
  int tasks_per_slot = 2;    // tasks in flight per worker slot (queued at the worker)
  bool UsesDds() const { return spawn_workers > 0 || min_workers > 0; }
};

// Workers over DDS; with --spawn-workers, started here and watched: the run fails when all of
// them have exited.
std::unique_ptr<coordinator::Evaluator> MakeDdsEvaluator(const Options& o, const pb::JobConfig& job,
                                                         coordinator::WorkerSpawner* spawner) {
  const std::string uri = wire::UseLoopbackConfigByDefault();
  coordinator::DdsEvaluatorOptions d;
  d.domain_id = static_cast<uint32_t>(o.domain);
  d.job_id = job.job_id();
  d.min_workers = static_cast<uint32_t>(o.min_workers > 0 ? o.min_workers : o.spawn_workers);
  d.task_timeout_s = o.task_timeout;
  d.tasks_per_slot = static_cast<uint32_t>(o.tasks_per_slot);
  try {
    wire::ValidateId(d.job_id, "job_id");
  } catch (const std::invalid_argument& e) {
    throw coordinator::ConfigError(e.what());
  }
  if (o.spawn_workers > 0) {
    const int spawned = o.spawn_workers;
    d.watchdog = [spawner, spawned] {
      for (const auto& [pid, code] : spawner->Reap()) {
        spdlog::warn("spawned worker pid {} exited with code {}", pid, code);
      }
      if (spawner->pids().empty()) {
        throw std::runtime_error("all " + std::to_string(spawned) + " spawned workers exited");
      }
    };
  }
  spdlog::info("evaluator: workers over DDS, domain {}, job {}, config {}", o.domain, d.job_id,
               uri);
  auto eval = std::make_unique<coordinator::DdsEvaluator>(d);
  if (o.spawn_workers > 0) {
    const char* backend = job.objective() == pb::OBJECTIVE_EPISODE ? "sim" : "analytic";
    spawner->Spawn(o.spawn_workers, coordinator::WorkerBinaryNextToThisExecutable(),
                   {"--backend", backend, "--domain", std::to_string(o.domain), "--job", d.job_id},
                   "local-" + std::to_string(getpid()));
  }
  return eval;
}

// The evaluator the options ask for. Throws coordinator::ConfigError for unusable options.
std::unique_ptr<coordinator::Evaluator> MakeEvaluator(const Options& o, const pb::JobConfig& job,
                                                      coordinator::WorkerSpawner* spawner) {
  if (o.UsesDds()) {
    if (o.local_threads != 0) {
      throw coordinator::ConfigError(
          "--local-threads: in-process threads and DDS workers (--spawn-workers, --min-workers) "
          "exclude each other");
    }
    return MakeDdsEvaluator(o, job, spawner);
  }
  int threads = o.local_threads;
  if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
  spdlog::info("evaluator: {} local threads", threads);
  return std::make_unique<coordinator::LocalEvaluator>(static_cast<std::size_t>(threads),
                                                       coordinator::MakeBackendFactory(job));
}

// The episode objective's defaults: the hand-tuned gains and the episode settings.
coordinator::JobDefaults Defaults() {
  coordinator::JobDefaults d;
  const control::Gains g = control::HandTunedGains();
  d.episode_initial = {g.k_fc, g.k_fp, g.k_hip, g.k_knee};
  const control::EpisodeParams e;
  d.episode.set_duration_s(e.duration_s);
  d.episode.set_stall_time_s(e.stall_time_s);
  d.episode.set_min_distance_m(e.min_distance_m);
  d.episode.set_speed_tolerance(e.speed_tolerance);
  d.episode.set_min_steps(e.min_steps);
  d.model = sim::ToProto(sim::ModelParams{});
  d.check_model = [](const pb::ModelParams& m) { sim::FromProto(m); };
  return d;
}

int Run(const Options& o) {
  pb::SweepCheckpoint checkpoint;
  pb::JobConfig job;
  fs::path out = o.out;
  if (!o.resume.empty()) {
    if (!out.empty() && fs::weakly_canonical(out) != fs::weakly_canonical(o.resume)) {
      throw coordinator::ConfigError("--out: a resumed run writes into its --resume directory");
    }
    out = o.resume;
    checkpoint = coordinator::Sweep::LoadCheckpoint(out);
    job = checkpoint.config();
    if (!o.config.empty()) {
      const pb::JobConfig given =
          coordinator::ResolveJobConfig(coordinator::LoadJobConfig(o.config), Defaults());
      if (given.SerializeAsString() != job.SerializeAsString()) {
        throw coordinator::ConfigError("--config: differs from the config of the run in --resume");
      }
    }
    spdlog::info("resuming {} at stage {} of {}", out.string(), checkpoint.stage() + 1,
                 job.speeds_size());
  } else {
    if (o.config.empty()) throw coordinator::ConfigError("--config is required (or --resume DIR)");
    if (out.empty()) throw coordinator::ConfigError("--out is required");
    job = coordinator::ResolveJobConfig(coordinator::LoadJobConfig(o.config), Defaults());
    if (fs::exists(out / "checkpoint.pb")) {
      throw coordinator::ConfigError("--out: " + out.string() +
                                     " already holds a run; continue it with --resume or choose "
                                     "another directory");
    }
    fs::create_directories(out);
    std::ofstream(out / "config.textproto") << coordinator::ToTextproto(job);
  }
  coordinator::WorkerSpawner spawner;  // outlives the evaluator: workers stop after it
  auto evaluator = MakeEvaluator(o, job, &spawner);
  std::unique_ptr<coordinator::Sweep> sweep =
      o.resume.empty() ? std::make_unique<coordinator::Sweep>(job, out, evaluator.get())
                       : std::make_unique<coordinator::Sweep>(checkpoint, out, evaluator.get());
  const pb::SweepCheckpoint done = sweep->Run();
  for (const auto& d : done.done()) {
    spdlog::info("speed {:.3g}: best cost {:.6g} after {} evaluations ({})", d.speed(),
                 d.best().cost(), d.evaluations(), d.stop_name());
  }
  spdlog::info("results in {}", (out / "results.json").string());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  spdlog::set_default_logger(spdlog::stderr_color_mt("ramone-coordinator"));
  CLI::App app{"Runs a CMA-ES speed sweep of RAMone's walking controller gains."};
  Options o;
  app.add_option("--config", o.config, "job config (textproto, schema pb.JobConfig)");
  app.add_option("--out", o.out, "output directory");
  app.add_option("--resume", o.resume, "continue the run in this directory from its checkpoint");
  app.add_option("--local-threads", o.local_threads,
                 "in-process evaluation threads (0: one per core)")
      ->check(CLI::Range(0, 1024));
  app.add_option("--spawn-workers", o.spawn_workers,
                 "start N local ramone-worker processes and evaluate on them over DDS")
      ->check(CLI::Range(0, 32));
  app.add_option("--min-workers", o.min_workers,
                 "evaluate on DDS workers; wait until N are live (default: --spawn-workers)")
      ->check(CLI::Range(0, 1024));
  app.add_option("--domain", o.domain, "DDS domain id (0..232)")->check(CLI::Range(0, 232));
  app.add_option("--task-timeout", o.task_timeout,
                 "seconds before an unanswered task is assigned to another worker")
      ->check(CLI::PositiveNumber);
  app.add_option("--tasks-per-slot", o.tasks_per_slot,
                 "tasks in flight per worker slot; more hides the round trip of cheap evaluations")
      ->check(CLI::Range(1, 1024));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : kBadInput;
  }
  try {
    return Run(o);
  } catch (const coordinator::ConfigError& e) {
    spdlog::error("{}", e.what());
    return kBadInput;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
}

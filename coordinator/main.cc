// ramone-coordinator: runs a job config's CMA-ES speed sweep and writes its results.
//
//   ramone-coordinator --config FILE --out DIR [--local-threads N] [--resume DIR]
//                      [--spawn-workers N] [--min-workers N] [--domain D] [--task-timeout S]
//                      [--tasks-per-slot K] [--worker-wait S]
//
// Evaluates in-process (--local-threads) unless --spawn-workers or --min-workers asks for
// workers over DDS; then deploy/cyclonedds/loopback.xml is the DDS config when CYCLONEDDS_URI
// is unset.
//
// SIGINT/SIGTERM: the run stops at its next complete checkpoint (in-process: after the running
// generation; over DDS: at once, the last generation's checkpoint stands), prints its final counts
// and exits 130/143; --resume continues it. A second signal ends the process at once.
//
// Exit codes: 0 done, 2 bad command line, config or checkpoint (the message names the field),
// 1 failure, 130/143 stopped by SIGINT/SIGTERM.
#include <pthread.h>
#include <signal.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include "control/episode_params.h"
#include "control/gains.h"
#include "control/gait_library.h"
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
constexpr double kMaxSeconds = 1e6;  // s; ~11.6 days, far from the ns clock's overflow

// The signal that asked the run to stop (0: none) and the DDS evaluator to stop with it.
std::atomic<int> g_stop_signal{0};
std::atomic<coordinator::DdsEvaluator*> g_dds{nullptr};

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
  double worker_wait = 120;  // s without a worker that can serve the job before giving up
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
  if (job.has_robot_validation()) d.robot_task_timeout_s = job.robot_validation().task_timeout_s();
  d.tasks_per_slot = static_cast<uint32_t>(o.tasks_per_slot);
  d.objective = job.objective();
  d.startup_timeout_s = o.worker_wait;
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
  g_dds = eval.get();
  if (o.spawn_workers > 0) {
    // A spawned worker's exit wakes the evaluator, whose watchdog reaps it at once.
    spawner->OnExit(eval->Waker());
    const char* backend =
        job.objective() == pb::OBJECTIVE_EPISODE || job.objective() == pb::OBJECTIVE_GAIT_DESIGN
            ? "sim"
            : "analytic";
    spawner->Spawn(o.spawn_workers, coordinator::WorkerBinaryNextToThisExecutable(),
                   {"--backend", backend, "--domain", std::to_string(o.domain), "--job", d.job_id},
                   "local-" + std::to_string(getpid()));
  }
  return eval;
}

// Throws coordinator::ConfigError for options the evaluator cannot work with; changes nothing.
void CheckEvaluatorOptions(const Options& o, const pb::JobConfig& job) {
  if (o.UsesDds()) {
    if (o.local_threads != 0) {
      throw coordinator::ConfigError(
          "--local-threads: in-process threads and DDS workers (--spawn-workers, --min-workers) "
          "exclude each other");
    }
    try {
      wire::ValidateId(job.job_id(), "job_id");
    } catch (const std::invalid_argument& e) {
      throw coordinator::ConfigError(e.what());
    }
  } else if (job.has_robot_validation()) {
    throw coordinator::ConfigError(
        "robot_validation: the robot stage needs DDS workers and a robot worker (--min-workers); "
        "in-process threads only simulate");
  }
}

// The evaluator the options ask for (CheckEvaluatorOptions passed).
std::unique_ptr<coordinator::Evaluator> MakeEvaluator(const Options& o, const pb::JobConfig& job,
                                                      coordinator::WorkerSpawner* spawner) {
  if (o.UsesDds()) return MakeDdsEvaluator(o, job, spawner);
  int threads = o.local_threads;
  if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
  spdlog::info("evaluator: {} local threads", threads);
  return std::make_unique<coordinator::LocalEvaluator>(static_cast<std::size_t>(threads),
                                                       coordinator::MakeBackendFactory(job));
}

// The episode objective's defaults: the hand-tuned gains and the episode settings.
coordinator::JobDefaults Defaults() {
  coordinator::JobDefaults d;
  const auto hand = control::GainValues(control::HandTunedGains());
  d.episode_initial.assign(hand.begin(), hand.end());
  d.episode = control::ToProto(control::EpisodeParams{});
  d.model = sim::ToProto(sim::ModelParams{});
  d.check_model = [](const pb::ModelParams& m) { sim::FromProto(m); };
  try {
    d.gait_library = control::DefaultGaitLibrary().content_hash();
    d.library_hash = [](const std::string& path) {
      return control::LoadGaitLibrary(path).content_hash();
    };
    d.library_design = [](double speed) -> std::optional<pb::GaitDesign> {
      for (const control::Gait& g : control::DefaultGaitLibrary().gaits()) {
        if (std::abs(g.speed - speed) < 1e-9 && g.proto.has_design()) return g.proto.design();
      }
      return std::nullopt;
    };
  } catch (const std::exception& e) {
    spdlog::warn("no built-in gait library: {}", e.what());
  }
  return d;
}

// A new run's --out: a directory that does not hold a run yet, or that can be created (its
// nearest existing ancestor a writable directory). Checks only: a refused command line leaves
// --out untouched. Every problem is bad input (ConfigError, exit 2), named after the option.
void CheckOutDir(const fs::path& out) {
  std::error_code ec;
  if (fs::exists(out / "checkpoint.pb", ec) || fs::exists(out / "config.textproto", ec)) {
    throw coordinator::ConfigError("--out: " + out.string() +
                                   " already holds a run; continue it with --resume or choose "
                                   "another directory");
  }
  if (fs::exists(out, ec) && !fs::is_directory(out, ec)) {
    throw coordinator::ConfigError("--out: " + out.string() + " exists and is not a directory");
  }
  fs::path existing = fs::absolute(out, ec);
  while (!existing.empty() && !fs::exists(existing, ec) && existing != existing.parent_path()) {
    existing = existing.parent_path();
  }
  if (!fs::is_directory(existing, ec) || ::access(existing.c_str(), W_OK | X_OK) != 0) {
    throw coordinator::ConfigError("--out: " + out.string() + " cannot be created in " +
                                   existing.string() + " (not a writable directory)");
  }
}

// Creates the checked --out (CheckOutDir) when missing.
void CreateOutDir(const fs::path& out) {
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) {
    throw coordinator::ConfigError("--out: cannot create " + out.string() + ": " + ec.message());
  }
  if (::access(out.c_str(), W_OK | X_OK) != 0) {
    throw coordinator::ConfigError("--out: " + out.string() + " is not writable");
  }
}

// A number of seconds in (0, 1e6]; NaN, inf and the values that overflow the nanosecond clock
// are refused (CLI::PositiveNumber lets NaN through).
CLI::Validator Seconds() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        double v = 0;
        try {
          std::size_t used = 0;
          v = std::stod(text, &used);
          if (used != text.size()) return "not a number: " + text;
        } catch (const std::exception&) {
          return "not a number: " + text;
        }
        if (!(v > 0 && v <= kMaxSeconds)) return "must be within (0, 1e6] s, got " + text;
        return "";
      },
      "(0, 1e6] s");
}

// What a run starts from: its resolved job, its directory and, resumed, its checkpoint.
struct RunStart {
  pb::SweepCheckpoint checkpoint;
  pb::JobConfig job;
  fs::path out;
};

// --resume DIR: the run's checkpoint, checked against this build and any --config given.
RunStart ResumedRun(const Options& o) {
  RunStart r;
  if (!o.out.empty() && fs::weakly_canonical(o.out) != fs::weakly_canonical(o.resume)) {
    throw coordinator::ConfigError("--out: a resumed run writes into its --resume directory");
  }
  r.out = o.resume;
  r.checkpoint = coordinator::Sweep::LoadCheckpoint(r.out);
  r.job = r.checkpoint.config();
  coordinator::CheckGaitLibrary(r.job, Defaults().gait_library);
  if (r.job.objective() == pb::OBJECTIVE_EPISODE && !r.job.has_gait_library()) {
    spdlog::warn("the run's config records no gait library: it cannot be checked");
  }
  if (!o.config.empty()) {
    const pb::JobConfig given =
        coordinator::ResolveJobConfig(coordinator::LoadJobConfig(o.config), Defaults());
    if (given.SerializeAsString() != r.job.SerializeAsString()) {
      throw coordinator::ConfigError("--config: differs from the config of the run in --resume");
    }
  }
  spdlog::info("resuming {} at stage {} of {}", r.out.string(), r.checkpoint.stage() + 1,
               r.job.speeds_size());
  return r;
}

// --config and --out: the resolved job and a directory it may be written to.
RunStart NewRun(const Options& o) {
  RunStart r;
  r.out = o.out;
  if (o.config.empty()) throw coordinator::ConfigError("--config is required (or --resume DIR)");
  if (r.out.empty()) throw coordinator::ConfigError("--out is required");
  r.job = coordinator::ResolveJobConfig(coordinator::LoadJobConfig(o.config), Defaults());
  try {
    wire::ValidateId(r.job.job_id(), "job_id");
  } catch (const std::invalid_argument& e) {
    throw coordinator::ConfigError(e.what());
  }
  CheckOutDir(r.out);
  return r;
}

int Run(const Options& o) {
  const RunStart start = o.resume.empty() ? NewRun(o) : ResumedRun(o);
  const pb::SweepCheckpoint& checkpoint = start.checkpoint;
  const pb::JobConfig& job = start.job;
  const fs::path& out = start.out;
  // Every check before anything is written: a refused command line changes nothing on disk.
  CheckEvaluatorOptions(o, job);
  coordinator::WorkerSpawner spawner;  // outlives the evaluator: workers stop after it
  auto evaluator = MakeEvaluator(o, job, &spawner);
  if (o.resume.empty()) CreateOutDir(out);  // the Sweep writes config.textproto into it
  if (g_stop_signal != 0 && g_dds != nullptr) g_dds.load()->RequestStop();
  std::unique_ptr<coordinator::Sweep> sweep =
      o.resume.empty() ? std::make_unique<coordinator::Sweep>(job, out, evaluator.get())
                       : std::make_unique<coordinator::Sweep>(checkpoint, out, evaluator.get());
  sweep->SetStopFlag(&g_stop_signal);
  const auto final_counts = [&] {
    spdlog::info("final counts: {} of {} stages done, evaluations {} of a budget of {}",
                 sweep->stages_done(), job.speeds_size(), sweep->evaluations(), sweep->budget());
  };
  pb::SweepCheckpoint done;
  try {
    done = sweep->Run();
  } catch (const std::exception& e) {
    const int sig = g_stop_signal;
    if (sig == 0) {
      final_counts();
      throw;
    }
    g_dds = nullptr;
    evaluator.reset();  // its own final counts (DDS)
    final_counts();
    spdlog::warn("stopped by signal {}; continue with --resume {}", sig, out.string());
    return 128 + sig;
  }
  g_dds = nullptr;
  evaluator.reset();
  final_counts();
  if (g_stop_signal != 0) {
    // The last stage was already finishing: the run is complete, nothing is left to resume.
    spdlog::info("signal {} came as the last stage finished: the run is complete",
                 g_stop_signal.load());
  }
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
                 "seconds before an unanswered task is assigned to another worker (0, 1e6]")
      ->check(Seconds());
  app.add_option("--worker-wait", o.worker_wait,
                 "seconds to wait for a worker that can serve the job (at the start, or when all "
                 "are gone) before giving up with exit 1 (0, 1e6], default 120")
      ->check(Seconds());
  app.add_option("--tasks-per-slot", o.tasks_per_slot,
                 "tasks in flight per worker slot; more hides the round trip of cheap evaluations")
      ->check(CLI::Range(1, 1024));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : kBadInput;
  }
  // SIGINT/SIGTERM go to one thread (blocked in all others, DDS's included).
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  std::atomic<bool> running{true};
  std::thread signal_thread([&] {
    for (;;) {
      int sig = 0;
      sigwait(&signals, &sig);
      if (!running) return;
      if (g_stop_signal.exchange(sig) != 0) {
        spdlog::warn("signal {} again: exiting at once", sig);
        std::_Exit(128 + sig);
      }
      spdlog::warn("signal {}: stopping at the next checkpoint (again to exit at once)", sig);
      if (auto* dds = g_dds.load()) dds->RequestStop();
    }
  });
  const auto finish = [&](int rc) {
    running = false;
    pthread_kill(signal_thread.native_handle(), SIGTERM);
    signal_thread.join();
    return rc;
  };
  try {
    return finish(Run(o));
  } catch (const coordinator::ConfigError& e) {
    spdlog::error("{}", e.what());
    return finish(kBadInput);
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return finish(g_stop_signal != 0 ? 128 + g_stop_signal : 1);
  }
}

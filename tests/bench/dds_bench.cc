// dds_bench: the service's speed over loopback DDS with real ramone-worker processes.
//
//   BM_AnalyticThroughput/workers/batch/tasks_per_slot
//     analytic (sphere, 4-D) tasks through DdsEvaluator: evaluations per second
//     (items_per_second) and the coordinator's CPU time per evaluation
//     (coord_cpu_us: user + system time of this process, all its threads, DDS's included,
//     divided by the evaluations; the workers' CPU is not in it).
//   BM_SimScaling/workers
//     a fixed batch of 16 walking episodes (hand-tuned gains, 0.4 m/s, 7 s) on 1 or 2 sim
//     workers with one slot each: wall time per batch, the workers' CPU time per episode, and
//     worker_cpu_share = workers' CPU time / (wall time * workers), which shows how much of the
//     machine the workers had (other processes on the cores lower it).
//
// Uses deploy/cyclonedds/loopback.xml unless CYCLONEDDS_URI is set; DDS domains D..D+9 with
// --domain D (default 100, 0..223), so that two users of one host need not collide.
#include <benchmark/benchmark.h>
#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "control/episode_params.h"
#include "control/hzd_controller.h"
#include "coordinator/dds_evaluator.h"
#include "coordinator/worker_spawner.h"
#include "proto/dds_config.h"
#include "sim/model_params.h"

namespace {

using namespace ramone;

double ProcessCpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

// CPU seconds (user + system) a process has used so far, from /proc/<pid>/stat.
double ProcessCpuSeconds(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string stat((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::istringstream fields(stat.substr(stat.rfind(')') + 2));
  std::string f;
  double ticks = 0;
  for (int i = 3; i <= 15 && fields >> f; ++i) {
    if (i == 14 || i == 15) ticks += std::stod(f);  // utime, stime
  }
  return ticks / static_cast<double>(sysconf(_SC_CLK_TCK));
}

uint32_t g_domain = 100;  // --domain: the first of the ten domains used (tests/dds_domains.cmake)

struct Service {
  Service(uint32_t domain, const std::string& job, int workers, const char* backend,
          uint32_t tasks_per_slot)
      : eval([&] {
          coordinator::DdsEvaluatorOptions o;
          o.domain_id = domain;
          o.job_id = job;
          o.min_workers = static_cast<uint32_t>(workers);
          o.tasks_per_slot = tasks_per_slot;
          o.task_timeout_s = 120;
          return o;
        }()) {
    spawner.Spawn(workers, RAMONE_WORKER_BINARY,
                  {"--backend", backend, "--domain", std::to_string(domain), "--job", job}, job);
    eval.WaitForWorkers(static_cast<uint32_t>(workers), 60);
  }
  coordinator::WorkerSpawner spawner;  // stops the workers after the evaluator is gone
  coordinator::DdsEvaluator eval;
};

void BM_AnalyticThroughput(benchmark::State& state) {
  const int workers = static_cast<int>(state.range(0));
  const int batch = static_cast<int>(state.range(1));
  const auto per_slot = static_cast<uint32_t>(state.range(2));
  Service s(g_domain + static_cast<uint32_t>(workers), "bench-analytic", workers, "analytic",
            per_slot);
  std::vector<pb::Task> tasks(static_cast<size_t>(batch));
  for (int i = 0; i < batch; ++i) {
    tasks[i].set_task_id(static_cast<uint64_t>(i));
    tasks[i].set_objective(pb::OBJECTIVE_SPHERE);
    for (int d = 0; d < 4; ++d) tasks[i].add_x(0.1 * (i + d));
  }
  s.eval.EvaluateBatch(tasks);  // warm up: discovery and matching done
  const double cpu0 = ProcessCpuSeconds();
  int64_t evals = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(s.eval.EvaluateBatch(tasks));
    evals += batch;
  }
  state.SetItemsProcessed(evals);
  state.counters["coord_cpu_us"] = 1e6 * (ProcessCpuSeconds() - cpu0) / static_cast<double>(evals);
}
BENCHMARK(BM_AnalyticThroughput)
    ->ArgNames({"workers", "batch", "per_slot"})
    ->Args({1, 8, 2})
    ->Args({2, 8, 2})
    ->Args({1, 1024, 2})
    ->Args({2, 1024, 2})
    ->Args({1, 1024, 64})
    ->Args({2, 1024, 64})
    ->UseRealTime()
    ->Unit(benchmark::kMicrosecond);

void BM_SimScaling(benchmark::State& state) {
  const int workers = static_cast<int>(state.range(0));
  Service s(g_domain + 6 + static_cast<uint32_t>(workers), "bench-sim", workers, "sim", 1);
  const control::Gains g = control::HandTunedGains();
  std::vector<pb::Task> tasks(16);
  for (size_t i = 0; i < tasks.size(); ++i) {
    tasks[i].set_task_id(i);
    tasks[i].set_objective(pb::OBJECTIVE_EPISODE);
    // Slightly different gains per task, as in a CMA-ES generation.
    const double f = 1.0 + 0.01 * static_cast<double>(i);
    for (double v : {g.k_fc * f, g.k_fp * f, g.k_hip * f, g.k_knee * f}) tasks[i].add_x(v);
    tasks[i].set_speed(0.4);
    // A sim worker runs exactly the task's model and episode: the default ones.
    *tasks[i].mutable_model() = sim::ToProto(sim::ModelParams{});
    *tasks[i].mutable_episode() = control::ToTaskProto(control::EpisodeParams{});
  }
  double worker_cpu0 = 0;
  for (pid_t pid : s.spawner.pids()) worker_cpu0 += ProcessCpuSeconds(pid);
  const auto t0 = std::chrono::steady_clock::now();
  for (auto _ : state) {
    const auto results = s.eval.EvaluateBatch(tasks);
    for (const auto& r : results) {
      if (!r.error().empty()) state.SkipWithError(r.error().c_str());
    }
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  double worker_cpu = -worker_cpu0;
  for (pid_t pid : s.spawner.pids()) worker_cpu += ProcessCpuSeconds(pid);
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(tasks.size()));
  // Share of the workers' wall time they actually ran: about 1 on an otherwise idle machine,
  // lower when other processes take the cores.
  state.counters["worker_cpu_share"] = worker_cpu / (wall * workers);
  state.counters["worker_cpu_s_per_episode"] =
      worker_cpu / static_cast<double>(state.iterations() * static_cast<int64_t>(tasks.size()));
}
BENCHMARK(BM_SimScaling)
    ->ArgName("workers")
    ->Arg(1)
    ->Arg(2)
    ->Iterations(2)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

}  // namespace

// Takes "--domain D" or "--domain=D" out of argv (google benchmark refuses flags it does not
// know). Returns false for a bad value.
static bool TakeDomain(int* argc, char** argv) {
  int out = 1;
  for (int i = 1; i < *argc; ++i) {
    std::string a = argv[i];
    std::string value;
    if (a == "--domain" && i + 1 < *argc) {
      value = argv[++i];
    } else if (a.rfind("--domain=", 0) == 0) {
      value = a.substr(9);
    } else {
      argv[out++] = argv[i];
      continue;
    }
    char* end = nullptr;
    const long d = std::strtol(value.c_str(), &end, 10);
    if (value.empty() || *end != '\0' || d < 0 || d > 223) {
      std::fprintf(stderr, "--domain: must be an integer within [0, 223], got '%s'\n",
                   value.c_str());
      return false;
    }
    g_domain = static_cast<uint32_t>(d);
  }
  *argc = out;
  return true;
}

int main(int argc, char** argv) {
  ramone::wire::UseLoopbackConfigByDefault();
  if (!TakeDomain(&argc, argv)) return 2;
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 2;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

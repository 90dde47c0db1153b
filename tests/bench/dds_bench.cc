// dds_bench: the service's speed over loopback DDS with real ramone-worker processes.
//
//   BM_AnalyticThroughput/workers/batch/tasks_per_slot
//     analytic (sphere, 4-D) tasks through DdsEvaluator: evaluations per second
//     (items_per_second) and the coordinator's CPU time per evaluation
//     (coord_cpu_us: user + system time of this process, all its threads, DDS's included,
//     divided by the evaluations; the workers' CPU is not in it).
//   BM_SimScaling/workers
//     a fixed batch of 8 walking episodes (hand-tuned gains, 0.4 m/s, 7 s) on 1 or 2 sim
//     workers with one slot each: wall time per batch.
//
// Uses deploy/cyclonedds/loopback.xml unless CYCLONEDDS_URI is set; domains 40..49.
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <string>
#include <vector>

#include "control/hzd_controller.h"
#include "coordinator/dds_evaluator.h"
#include "coordinator/worker_spawner.h"
#include "proto/dds_config.h"

namespace {

using namespace ramone;

double ProcessCpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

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
  Service s(40 + static_cast<uint32_t>(workers), "bench-analytic", workers, "analytic", per_slot);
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
  Service s(46 + static_cast<uint32_t>(workers), "bench-sim", workers, "sim", 1);
  const control::Gains g = control::HandTunedGains();
  std::vector<pb::Task> tasks(8);
  for (size_t i = 0; i < tasks.size(); ++i) {
    tasks[i].set_task_id(i);
    tasks[i].set_objective(pb::OBJECTIVE_EPISODE);
    // Slightly different gains per task, as in a CMA-ES generation.
    const double f = 1.0 + 0.01 * static_cast<double>(i);
    for (double v : {g.k_fc * f, g.k_fp * f, g.k_hip * f, g.k_knee * f}) tasks[i].add_x(v);
    tasks[i].set_speed(0.4);
  }
  for (auto _ : state) {
    const auto results = s.eval.EvaluateBatch(tasks);
    for (const auto& r : results) {
      if (!r.error().empty()) state.SkipWithError(r.error().c_str());
    }
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(tasks.size()));
}
BENCHMARK(BM_SimScaling)
    ->ArgName("workers")
    ->Arg(1)
    ->Arg(2)
    ->Iterations(2)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  ramone::wire::UseLoopbackConfigByDefault();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 2;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

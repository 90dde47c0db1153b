// dds_intruder: publishes noise into a job's DDS partitions, for the integration tests.
//
//   dds_intruder --domain D --job ID --seconds S [--flood-ids N] [--fake-workers N]
//
// Every 5 ms, until S seconds passed: garbage bodies on the Result, Task and
// WorkerStatus topics, valid Results for task ids that were never assigned, and
// Results and statuses naming another job, all in the partitions of job ID (results in
// worker "intruder"'s)
// (tasks to every worker of the job through the partition wildcard
// "ramone/<job>/*"). Prints how many samples of each kind it sent.
//
// --flood-ids N: instead, worker statuses under N distinct new ids ("flood-0", "flood-1", ...,
// each announcing a free analytic slot), as fast as DDS takes them, then again from the start
// until S seconds passed: a worker table that never forgets grows without bound.
// --fresh-ids N: instead, every --tick-ms (default 250) milliseconds N statuses under ids never
// sent before ("fresh-<pid>-0", "fresh-<pid>-1", ...), from one writer, until S seconds passed;
// prints how many it sent and how many ticks ran late (the writer could not keep the rate),
// also when stopped by SIGINT or SIGTERM.
// --fake-workers N: instead, N workers ("fake-0" ...) that heartbeat every 250 ms with one free
// analytic slot and read their task partitions, but never answer a task; each has a status
// writer of its own (a real worker's writer speaks for one id), all in one participant.
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <memory>
#include <thread>
#include <vector>

#include "proto/dds_channel.h"
#include "proto/dds_config.h"
#include "proto/dds_participant.h"
#include "proto/task.pb.h"

namespace {
std::atomic<bool> g_stop{false};  // SIGINT / SIGTERM: stop and print the counts
void Stop(int) { g_stop = true; }
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"dds_intruder: noise on a job's DDS topics"};
  uint32_t domain = 0;
  std::string job;
  double seconds = 5;
  app.add_option("--domain", domain)->required();
  app.add_option("--job", job)->required();
  app.add_option("--seconds", seconds);
  uint32_t flood = 0, fakes = 0, fresh = 0, tick_ms = 250;
  app.add_option("--flood-ids", flood, "statuses under this many distinct new worker ids");
  app.add_option("--fresh-ids", fresh, "statuses under this many never-sent ids per tick");
  app.add_option("--tick-ms", tick_ms, "the --fresh-ids period")->check(CLI::Range(1, 60000));
  app.add_option("--fake-workers", fakes, "workers that read tasks and never answer");
  CLI11_PARSE(app, argc, argv);

  using namespace ramone;
  wire::UseLoopbackConfigByDefault();
  wire::Participant p(domain);
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  const auto status_of = [&job](const std::string& id) {
    pb::WorkerStatus s;
    s.set_worker_id(id);
    s.set_job_id(job);
    s.set_backend(pb::BACKEND_ANALYTIC);
    s.set_slots(1);
    s.set_free_slots(1);
    s.set_host("intruder");
    return s;
  };
  if (flood > 0) {
    wire::EnvelopeWriter status(p, wire::Channel::kWorkerStatus, wire::JobPartition(job));
    uint64_t sent = 0;
    while (std::chrono::steady_clock::now() < until) {
      const std::string id = "flood-" + std::to_string(sent % flood);
      status.Send(id, 0, job, status_of(id));
      if (++sent % 256 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    spdlog::info("dds_intruder: sent {} statuses under {} distinct worker ids", sent,
                 std::min<uint64_t>(sent, flood));
    return 0;
  }
  if (fresh > 0) {
    std::signal(SIGINT, Stop);
    std::signal(SIGTERM, Stop);
    wire::EnvelopeWriter status(p, wire::Channel::kWorkerStatus, wire::JobPartition(job));
    const std::string prefix = "fresh-" + std::to_string(getpid()) + "-";
    const auto tick = std::chrono::milliseconds(tick_ms);
    auto next = std::chrono::steady_clock::now();
    uint64_t sent = 0, late = 0;
    while (!g_stop && std::chrono::steady_clock::now() < until) {
      for (uint32_t i = 0; i < fresh; ++i) {
        const std::string id = prefix + std::to_string(sent++);
        status.Send(id, 0, job, status_of(id));
      }
      next += tick;
      if (std::chrono::steady_clock::now() > next) {
        ++late;
        next = std::chrono::steady_clock::now();
      }
      std::this_thread::sleep_until(next);
    }
    spdlog::info("dds_intruder: sent {} statuses under as many fresh worker ids ({} late ticks)",
                 sent, late);
    return 0;
  }
  if (fakes > 0) {
    std::vector<std::unique_ptr<wire::EnvelopeWriter>> writers;
    std::vector<std::unique_ptr<wire::EnvelopeReader>> readers;
    for (uint32_t i = 0; i < fakes; ++i) {
      writers.push_back(std::make_unique<wire::EnvelopeWriter>(p, wire::Channel::kWorkerStatus,
                                                               wire::JobPartition(job)));
      readers.push_back(std::make_unique<wire::EnvelopeReader>(
          p, wire::Channel::kTask, wire::WorkerPartition(job, "fake-" + std::to_string(i))));
    }
    uint64_t swallowed = 0;
    while (std::chrono::steady_clock::now() < until) {
      for (uint32_t i = 0; i < fakes; ++i) {
        const std::string id = "fake-" + std::to_string(i);
        writers[i]->Send(id, 0, job, status_of(id));
        swallowed += readers[i]->TakeRaw().size();
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(250));
    }
    spdlog::info("dds_intruder: {} fake workers swallowed {} task(s)", fakes, swallowed);
    return 0;
  }
  wire::EnvelopeWriter results(p, wire::Channel::kResult, wire::WorkerPartition(job, "intruder"));
  wire::EnvelopeWriter status(p, wire::Channel::kWorkerStatus, wire::JobPartition(job));
  wire::EnvelopeWriter tasks(p, wire::Channel::kTask, wire::JobPartition(job) + "/*");
  const std::string garbage("\xff\xff\xff\xff\xff\x01\x02 not protobuf", 20);
  uint64_t n = 0;
  while (std::chrono::steady_clock::now() < until) {
    results.SendBytes("intruder", 1000 + n, job, garbage);
    tasks.SendBytes("intruder", 1000 + n, job, garbage);
    status.SendBytes("intruder", 0, job, garbage);
    pb::Result fake;
    fake.set_task_id(0xABCD000000ull + n);
    fake.set_job_id(job);
    fake.set_worker_id("intruder");
    fake.set_cost(-1e300);  // would win every generation if it were believed
    results.Send("intruder", fake.task_id(), job, fake);
    fake.set_job_id("another-job");
    results.Send("intruder", fake.task_id(), "another-job", fake);
    ++n;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  spdlog::info(
      "dds_intruder: sent {} rounds of garbage results, tasks and statuses, unknown-task "
      "results and other-job results",
      n);
  return 0;
}

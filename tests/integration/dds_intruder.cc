// dds_intruder: publishes noise into a job's DDS partitions, for the integration tests.
//
//   dds_intruder --domain D --job ID --seconds S
//
// Every 5 ms, until S seconds passed: garbage bodies on the Result, Task and
// WorkerStatus topics, valid Results for task ids that were never assigned, and
// Results and statuses naming another job, all in the partitions of job ID
// (tasks to every worker of the job through the partition wildcard
// "ramone/<job>/*"). Prints how many samples of each kind it sent.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <thread>

#include "proto/dds_channel.h"
#include "proto/dds_config.h"
#include "proto/dds_participant.h"
#include "proto/ramone.pb.h"

int main(int argc, char** argv) {
  CLI::App app{"dds_intruder: noise on a job's DDS topics"};
  uint32_t domain = 0;
  std::string job;
  double seconds = 5;
  app.add_option("--domain", domain)->required();
  app.add_option("--job", job)->required();
  app.add_option("--seconds", seconds);
  CLI11_PARSE(app, argc, argv);

  using namespace ramone;
  wire::UseLoopbackConfigByDefault();
  wire::Participant p(domain);
  wire::EnvelopeWriter results(p, wire::Channel::kResult, wire::JobPartition(job));
  wire::EnvelopeWriter status(p, wire::Channel::kWorkerStatus, wire::JobPartition(job));
  wire::EnvelopeWriter tasks(p, wire::Channel::kTask, wire::JobPartition(job) + "/*");
  const std::string garbage("\xff\xff\xff\xff\xff\x01\x02 not protobuf", 20);
  uint64_t n = 0;
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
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

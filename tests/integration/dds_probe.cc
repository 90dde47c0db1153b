// dds_probe: a participant that tries things on a job's topics, for the security tests.
//
//   dds_probe --domain D --job ID --mode watch   [--seconds S]
//       reads every task of the job (partition "ramone/<job>/*") and prints one line
//       "task <worker id> <task id>" per task (flushed), then "probe: saw N task(s)"
//   dds_probe --domain D --job ID --mode publish [--seconds S]
//       creates a Result writer in worker "probe"'s partition; when DDS refuses it, prints
//       "probe: result writer refused: <error>" and exits 3; otherwise publishes forged
//       results (cost -1e300, task ids never assigned) for S seconds and prints how many
//   dds_probe --domain D --job ID --mode forge --as W [--seconds S]
//       reads "task <worker id> <task id>" lines on stdin (a watch probe's output) and
//       answers each task of worker W at once with a forged result under W's id (cost
//       -1e300); meanwhile publishes W's status (64 slots) and disposes it, every 5 ms. Its
//       result writer is in W's partition; when DDS refuses that (DDS Security: the identity
//       is not W's), it prints "probe: result writer in W's partition refused: <error>" and
//       writes from the partition of its own identity (RAMONE_DDS_IDENTITY) instead
//
// SIGTERM or SIGINT ends a mode early (with its summary). The identity is whatever CYCLONEDDS_URI
// and RAMONE_DDS_IDENTITY give it. Prints, at the end, how many coordinator readers its writers
// matched. Exit codes: 0 done, 3 writer refused, 1 other DDS failure, 2 bad command line.
#include <poll.h>
#include <signal.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <thread>

#include "proto/dds_channel.h"
#include "proto/dds_check.h"
#include "proto/dds_config.h"
#include "proto/dds_participant.h"
#include "proto/task.pb.h"

namespace {

using namespace ramone;
using Clock = std::chrono::steady_clock;

// SIGTERM/SIGINT end the mode's loop early; its summary line is still printed.
std::atomic<bool> stop_requested{false};
void RequestStop(int) { stop_requested = true; }

template <class T>
bool Running(T until) {
  return !stop_requested && Clock::now() < until;
}

int Watch(const wire::Participant& p, const std::string& job, double seconds) {
  wire::EnvelopeReader tasks(p, wire::Channel::kTask, wire::JobPartition(job) + "/*");
  uint64_t n = 0;
  const auto until = Clock::now() + std::chrono::duration<double>(seconds);
  while (Running(until)) {
    for (const auto& t : tasks.TakeRaw()) {
      if (!t.has_data) continue;
      std::printf("task %s %llu\n", t.worker_id.c_str(),
                  static_cast<unsigned long long>(t.task_id));
      std::fflush(stdout);
      ++n;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  std::fprintf(stderr, "probe: saw %llu task(s), matched writers %u\n",
               static_cast<unsigned long long>(n), tasks.MatchedWriters());
  return 0;
}

pb::Result Forged(uint64_t task_id, const std::string& job, const std::string& worker) {
  pb::Result r;
  r.set_task_id(task_id);
  r.set_job_id(job);
  r.set_worker_id(worker);
  r.set_cost(-1e300);  // would win every generation if it were believed
  return r;
}

int Publish(const wire::Participant& p, const std::string& job, double seconds) {
  std::unique_ptr<wire::EnvelopeWriter> results;
  try {
    results = std::make_unique<wire::EnvelopeWriter>(p, wire::Channel::kResult,
                                                     wire::WorkerPartition(job, "probe"));
  } catch (const wire::DdsError& e) {
    std::fprintf(stderr, "probe: result writer refused: %s\n", e.what());
    return 3;
  }
  uint64_t n = 0;
  uint32_t matched = 0;
  const auto until = Clock::now() + std::chrono::duration<double>(seconds);
  while (Running(until)) {
    results->Send("probe", 0xABCD000000ull + n, job, Forged(0xABCD000000ull + n, job, "probe"));
    matched = std::max(matched, results->MatchedReaders());
    ++n;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  std::fprintf(stderr, "probe: sent %llu forged result(s), matched readers %u\n",
               static_cast<unsigned long long>(n), matched);
  return 0;
}

int Forge(const wire::Participant& p, const std::string& job, const std::string& as,
          double seconds) {
  std::unique_ptr<wire::EnvelopeWriter> writer;
  try {
    writer = std::make_unique<wire::EnvelopeWriter>(p, wire::Channel::kResult,
                                                    wire::WorkerPartition(job, as));
  } catch (const wire::DdsError& e) {
    std::fprintf(stderr, "probe: result writer in %s's partition refused: %s\n", as.c_str(),
                 e.what());
    const char* own = std::getenv("RAMONE_DDS_IDENTITY");
    writer = std::make_unique<wire::EnvelopeWriter>(
        p, wire::Channel::kResult, wire::WorkerPartition(job, own != nullptr ? own : "probe"));
  }
  wire::EnvelopeWriter& results = *writer;
  wire::EnvelopeWriter status(p, wire::Channel::kWorkerStatus, wire::JobPartition(job));
  pb::WorkerStatus s;
  s.set_worker_id(as);
  s.set_job_id(job);
  s.set_backend(pb::BACKEND_SIM);
  s.set_slots(64);
  uint64_t forged = 0, statuses = 0;
  uint32_t matched = 0;
  std::string pending;
  bool eof = false;
  auto next_status = Clock::now();
  const auto until = Clock::now() + std::chrono::duration<double>(seconds);
  while (Running(until)) {
    pollfd fd{STDIN_FILENO, POLLIN, 0};
    if (!eof && poll(&fd, 1, 1) > 0) {
      char buf[4096];
      const ssize_t got = read(STDIN_FILENO, buf, sizeof(buf));
      if (got <= 0) eof = true;
      if (got > 0) pending.append(buf, static_cast<size_t>(got));
      size_t nl;
      while ((nl = pending.find('\n')) != std::string::npos) {
        std::istringstream line(pending.substr(0, nl));
        pending.erase(0, nl + 1);
        std::string word, worker;
        uint64_t id = 0;
        if (line >> word >> worker >> id && word == "task" && worker == as) {
          results.Send(as, id, job, Forged(id, job, as));
          ++forged;
        }
      }
    } else if (eof) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    if (Clock::now() >= next_status) {
      status.Send(as, 0, job, s);
      status.Dispose(as);
      ++statuses;
      next_status = Clock::now() + std::chrono::milliseconds(5);
    }
    matched = std::max(matched, results.MatchedReaders());
  }
  std::fprintf(stderr,
               "probe: forged %llu result(s) and %llu status(es) as %s, matched readers %u\n",
               static_cast<unsigned long long>(forged), static_cast<unsigned long long>(statuses),
               as.c_str(), matched);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"dds_probe: tries things on a job's DDS topics"};
  uint32_t domain = 0;
  std::string job, mode, as;
  double seconds = 5;
  app.add_option("--domain", domain)->required();
  app.add_option("--job", job)->required();
  app.add_option("--mode", mode)->required()->check(CLI::IsMember({"watch", "publish", "forge"}));
  app.add_option("--as", as, "worker id to forge (mode forge)");
  app.add_option("--seconds", seconds);
  CLI11_PARSE(app, argc, argv);
  if (mode == "forge" && as.empty()) {
    std::fprintf(stderr, "--as: required with --mode forge\n");
    return 2;
  }
  struct sigaction sa {};
  sa.sa_handler = RequestStop;
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGINT, &sa, nullptr);
  try {
    wire::UseLoopbackConfigByDefault();
    wire::Participant p(domain);
    if (mode == "watch") return Watch(p, job, seconds);
    if (mode == "publish") return Publish(p, job, seconds);
    return Forge(p, job, as, seconds);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "probe: %s\n", e.what());
    return 1;
  }
}

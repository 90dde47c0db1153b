// ramone-worker: evaluates the tasks a coordinator assigns to it over DDS.
//
//   ramone-worker --backend analytic|sim [--slots N] [--domain D] [--job ID] [--id ID]
//
// Uses deploy/cyclonedds/loopback.xml when CYCLONEDDS_URI is unset. Ends cleanly
// on SIGINT/SIGTERM. Exit codes: 0 clean shutdown, 1 runtime failure, 2 bad
// command line.
#include <pthread.h>
#include <signal.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <memory>
#include <string>
#include <thread>

#include "proto/dds_config.h"
#include "proto/dds_participant.h"
#include "worker/analytic_backend.h"
#include "worker/sim_backend.h"
#include "worker/worker_service.h"

namespace {

using ramone::worker::Backend;

std::string HostName() {
  char buf[256] = {};
  if (gethostname(buf, sizeof(buf) - 1) != 0) return "localhost";
  return buf;
}

// Keeps only the characters a worker id may have.
std::string Sanitize(const std::string& s) {
  std::string out;
  for (char c : s) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '.' || c == '-';
    out.push_back(ok ? c : '_');
  }
  return out.substr(0, 48);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"ramone-worker: evaluates tasks assigned by a ramone-coordinator over DDS"};
  std::string backend_name;
  uint32_t slots = 1;
  uint32_t domain = 0;
  std::string job_id = "sweep";
  std::string worker_id;
  app.add_option("--backend", backend_name, "sim (walking episodes) or analytic (test functions)")
      ->required()
      ->check(CLI::IsMember({"sim", "analytic"}));
  app.add_option("--slots", slots, "evaluation slots (threads)")->check(CLI::Range(1, 256));
  app.add_option("--domain", domain, "DDS domain id")->check(CLI::Range(0, 232));
  app.add_option("--job", job_id, "job id (the coordinator's job_id), default sweep");
  app.add_option("--id", worker_id, "worker id, default <host>-<pid>");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }

  ramone::pb::BackendKind kind = ramone::pb::BACKEND_ANALYTIC;
  ramone::worker::BackendFactory factory;
  if (backend_name == "analytic") {
    factory = [] { return std::make_unique<ramone::worker::AnalyticBackend>(); };
  } else {
    // The built-in gait library, shared by the slots; each slot simulates the model every task
    // carries (built once per distinct model). The same as the coordinator's in-process
    // evaluation, so results do not depend on where they ran.
    kind = ramone::pb::BACKEND_SIM;
    auto gaits =
        std::make_shared<const ramone::control::GaitLibrary>(ramone::control::DefaultGaitLibrary());
    factory = [gaits] {
      return std::make_unique<ramone::worker::SimBackend>(gaits);
    };
  }
  if (worker_id.empty()) worker_id = Sanitize(HostName()) + "-" + std::to_string(getpid());
  try {
    ramone::wire::ValidateId(job_id, "--job");
    ramone::wire::ValidateId(worker_id, "--id");
  } catch (const std::invalid_argument& e) {
    spdlog::error("{}", e.what());
    return 2;
  }

  // SIGINT/SIGTERM go to one thread that shuts the service down (blocked in all
  // others, including the ones DDS starts).
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  try {
    const std::string uri = ramone::wire::UseLoopbackConfigByDefault();
    spdlog::info("worker {}: DDS domain {}, config {}", worker_id, domain, uri);
    ramone::wire::Participant participant(domain);
    ramone::worker::WorkerOptions options;
    options.job_id = job_id;
    options.worker_id = worker_id;
    options.slots = slots;
    options.version = RAMONE_VERSION;
    options.host = HostName();
    ramone::worker::WorkerService service(participant, options, kind, factory);
    std::atomic<bool> running{true};
    std::thread signal_thread([&] {
      int sig = 0;
      sigwait(&signals, &sig);
      if (running) spdlog::info("worker {}: signal {}, shutting down", worker_id, sig);
      service.Shutdown();
    });
    service.Run();
    // Wake the signal thread if no signal ended the run, then join it.
    running = false;
    pthread_kill(signal_thread.native_handle(), SIGTERM);
    signal_thread.join();
  } catch (const std::exception& e) {
    spdlog::error("worker {}: {}", worker_id, e.what());
    return 1;
  }
  return 0;
}

// ramone-worker: evaluates the tasks a coordinator assigns to it over DDS.
//
//   ramone-worker --backend analytic|sim [--slots N] [--domain D] [--job ID] [--id ID]
//   ramone-worker --backend robot --robot udp://HOST:PORT [--emulator [--auto-confirm]]
//       [--max-trials-per-hour N] [--trace-dir DIR] [--max-trace-mib M]
//       [trial limits: --min-speed --max-speed --min-gains --max-gains --max-duration
//        --max-stall-time --min-hip-height --max-pitch --max-start-push --max-start-lean
//        --max-step-recovery --min-steps --max-speed-tolerance --min-gate-scenarios
//        --gate-min-walking] ...
//
// The robot backend (docs/hardware.md) has one slot; the operator confirms every trial on
// this terminal (Enter during a trial is the emergency stop; so is SIGUSR1); --auto-confirm
// needs --emulator, a loopback robot address and the emulator's handshake (exit 2 otherwise).
// A task outside the trial limits is refused. SIGINT/SIGTERM also stop the motors.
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
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "control/gains.h"
#include "control/gait_library.h"
#include "proto/dds_config.h"
#include "proto/dds_participant.h"
#include "spdlog/fmt/fmt.h"
#include "worker/backend_factory.h"
#include "worker/robot/operator_console.h"
#include "worker/robot/trial_limits.h"
#include "worker/robot/udp_socket.h"
#include "worker/robot_backend.h"
#include "worker/worker_service.h"

namespace {

using ramone::worker::Backend;

std::atomic<bool> g_estop{false};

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

// What the command line says.
struct CommandLine {
  std::string backend_name;
  uint32_t slots = 1;
  uint32_t domain = 0;
  std::string job_id = "sweep";
  std::string worker_id;
  std::string robot_url;
  bool emulator = false;
  bool auto_confirm = false;
  int max_trials_per_hour = 20;
  std::string trace_dir;
  double max_trace_mib = 8;
  double progress_s = 30;
  // The trial limits: the worker's own, never the task's (worker/robot/trial_limits.h).
  ramone::robot::TrialLimits limits;
  std::vector<double> min_gains{limits.min_gains.begin(), limits.min_gains.end()};
  std::vector<double> max_gains{limits.max_gains.begin(), limits.max_gains.end()};
};

void AddOptions(CLI::App* app, CommandLine* c) {
  app->add_option("--backend", c->backend_name,
                  "sim (walking episodes), analytic (test functions) or robot (the UDP robot)")
      ->required()
      ->check(CLI::IsMember({"sim", "analytic", "robot"}));
  app->add_option("--robot", c->robot_url, "robot backend: the robot's address, udp://HOST:PORT");
  app->add_flag("--emulator", c->emulator,
                "robot backend: the robot is ramone-robot-emulator (needs a loopback address and "
                "the emulator's handshake; allows --auto-confirm and orbit starts)");
  app->add_flag("--auto-confirm", c->auto_confirm,
                "robot backend: start trials without asking (needs --emulator)");
  ramone::robot::TrialLimits& limits = c->limits;
  app->add_option("--min-speed", limits.min_speed, "robot trials: lowest speed, m/s (default 0.1)");
  app->add_option("--max-speed", limits.max_speed, "robot trials: highest speed, m/s (default 1)");
  app->add_option("--min-gains", c->min_gains,
                  "robot trials: lowest gains k_fc,k_fp,k_hip,k_knee (default 0,0,0,0)")
      ->delimiter(',')
      ->expected(ramone::control::kGainCount);
  app->add_option("--max-gains", c->max_gains,
                  "robot trials: highest gains k_fc,k_fp,k_hip,k_knee (default 1,2,2000,2000)")
      ->delimiter(',')
      ->expected(ramone::control::kGainCount);
  app->add_option("--max-duration", limits.max_duration_s,
                  "robot trials: longest episode, s (default 30)");
  app->add_option("--max-stall-time", limits.max_stall_time_s,
                  "robot trials: longest stall rule (no step for this long is a fall), s "
                  "(default 3)");
  app->add_option("--min-hip-height", limits.min_hip_height_m,
                  "robot trials: lowest fall height a task may set, m (default 0.2)");
  app->add_option("--max-pitch", limits.max_pitch_rad,
                  "robot trials: largest fall pitch a task may set, rad (default 0.9)");
  app->add_option("--max-start-push", limits.max_start_push,
                  "robot trials: largest start push a task may set, rad of knee extension per unit "
                  "of relative speed deficit (default 2.5: at most 1.25 rad early)");
  app->add_option("--max-start-lean", limits.max_start_lean,
                  "robot trials: largest start lean a task may set, rad per unit of relative speed "
                  "deficit (default 1: at most 0.5 rad further forward)");
  app->add_option("--max-step-recovery", limits.max_step_recovery,
                  "robot trials: largest step recovery a task may set, the start push's share at "
                  "every later touchdown (default 0: off, docs/hardware.md)");
  app->add_option("--max-restart-speed", limits.max_restart_speed,
                  "robot trials: largest desired speed up to which a task may restart a walk that "
                  "rolled back in double support, m/s (default 0: off, docs/hardware.md)");
  app->add_option("--min-steps", limits.min_steps,
                  "robot trials: fewest steps the gate's walking verdict may ask for (default 6)");
  app->add_option("--max-speed-tolerance", limits.max_speed_tolerance,
                  "robot trials: widest speed tolerance of the walking verdict (default 0.25)");
  app->add_option("--min-gate-scenarios", limits.min_gate_scenarios,
                  "robot trials: fewest held-out scenarios the sim-gate must have run "
                  "(default 0)");
  app->add_option("--gate-min-walking", limits.min_gate_walking,
                  "robot trials: lowest share of the gate's scenarios that must walk "
                  "(default 0.875)");
  app->add_option("--max-trials-per-hour", c->max_trials_per_hour, "robot backend: cap, default 20")
      ->check(CLI::Range(1, 3600));
  app->add_option("--trace-dir", c->trace_dir,
                  "robot backend: also write every trial's trace here (a local copy; the trace "
                  "goes to the coordinator with the result either way)");
  app->add_option("--max-trace-mib", c->max_trace_mib,
                  "robot backend: cap of a trial's compressed trace in a result, MiB (default 8; "
                  "a longer trace is sent with every k-th row; 0: send no trace)")
      ->check(CLI::Range(0.0, 256.0));
  app->add_option("--slots", c->slots, "evaluation slots (threads)")->check(CLI::Range(1, 256));
  app->add_option("--domain", c->domain, "DDS domain id")->check(CLI::Range(0, 232));
  app->add_option("--job", c->job_id, "job id (the coordinator's job_id), default sweep");
  app->add_option("--id", c->worker_id, "worker id, default <host>-<pid>");
  app->add_option("--progress-seconds", c->progress_s, "a progress line this often (s), default 30")
      ->check(CLI::Range(0.1, 86400.0));
}

// The robot backend's options from the command line. Throws std::invalid_argument (a bad
// command line).
ramone::worker::RobotBackendOptions RobotOptions(const CommandLine& c) {
  if (c.robot_url.empty())
    throw std::invalid_argument("--backend robot needs --robot udp://HOST:PORT");
  if (c.slots != 1) throw std::invalid_argument("--slots: the robot backend has exactly one slot");
  ramone::worker::RobotBackendOptions o;
  try {
    o.robot = ramone::robot::ParseRobotUrl(c.robot_url);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("--robot: ") + e.what());
  }
  o.emulator = c.emulator;
  o.auto_confirm = c.auto_confirm;
  if (c.auto_confirm && !c.emulator) {
    throw std::invalid_argument(
        "--auto-confirm needs --emulator (and a loopback robot address and the emulator's "
        "handshake): trials on a robot are confirmed by the operator");
  }
  ramone::robot::TrialLimits limits = c.limits;
  for (int i = 0; i < ramone::control::kGainCount; ++i) {
    limits.min_gains[i] = c.min_gains[i];
    limits.max_gains[i] = c.max_gains[i];
  }
  ramone::robot::Validate(limits);
  o.trial_limits = limits;
  o.max_trials_per_hour = c.max_trials_per_hour;
  o.trace_dir = c.trace_dir;
  if (!(c.max_trace_mib >= 0.0 && c.max_trace_mib <= 256.0)) {  // NaN passes CLI::Range
    throw std::invalid_argument(
        fmt::format("--max-trace-mib: must be within [0, 256], got {}", c.max_trace_mib));
  }
  o.max_trace_bytes = static_cast<std::size_t>(c.max_trace_mib * 1024.0 * 1024.0);
  o.gaits =
      std::make_shared<const ramone::control::GaitLibrary>(ramone::control::DefaultGaitLibrary());
  o.estop = &g_estop;
  return o;
}

// The robot backend, connected, behind the emergency stops (SIGUSR1; the operator console's key
// during a trial, which also confirms every trial unless auto_confirm). Its one slot takes it.
// Throws std::invalid_argument for bad options (exit 2), another exception when the robot
// cannot be reached (exit 1).
ramone::worker::BackendFactory RobotFactory(ramone::worker::RobotBackendOptions o) {
  signal(SIGUSR1, [](int) { g_estop.store(true); });
  ramone::robot::OperatorConsole* console = nullptr;
  if (!o.auto_confirm) {
    // Lives until the process ends (its reader thread may be blocked on the terminal).
    console = new ramone::robot::OperatorConsole(stdin, stderr, &g_estop);
    o.confirm = [console](const std::string& text) { return console->Confirm(text); };
  }
  auto backend = std::make_unique<ramone::worker::RobotBackend>(o);
  if (console != nullptr) {
    backend->set_trial_running_hook([console](bool running) { console->SetTrialRunning(running); });
  }
  auto robot_backend = std::make_shared<std::unique_ptr<Backend>>(std::move(backend));
  return [robot_backend] { return std::move(*robot_backend); };
}

// The worker id (--id, else <host>-<pid>), checked with the job id. Throws
// std::invalid_argument.
std::string WorkerId(const CommandLine& c) {
  const std::string id =
      c.worker_id.empty() ? Sanitize(HostName()) + "-" + std::to_string(getpid()) : c.worker_id;
  ramone::wire::ValidateId(c.job_id, "--job");
  ramone::wire::ValidateId(id, "--id");
  return id;
}

// Serves the coordinator until SIGINT/SIGTERM (blocked in `signals` on every thread) or the
// service ends. Returns the exit code.
int Serve(const CommandLine& c, const std::string& worker_id, ramone::pb::BackendKind kind,
          const ramone::worker::BackendFactory& factory, const sigset_t& signals) {
  try {
    const std::string uri = ramone::wire::UseLoopbackConfigByDefault();
    spdlog::info("worker {}: DDS domain {}, config {}", worker_id, c.domain, uri);
    ramone::wire::Participant participant(c.domain);
    ramone::worker::WorkerOptions options;
    options.job_id = c.job_id;
    options.worker_id = worker_id;
    options.slots = c.slots;
    options.version = RAMONE_VERSION;
    options.host = HostName();
    options.progress_period_s = c.progress_s;
    ramone::worker::WorkerService service(participant, options, kind, factory);
    std::atomic<bool> running{true};
    std::thread signal_thread([&] {
      int sig = 0;
      sigwait(&signals, &sig);
      g_estop.store(true);  // a robot's motors go off at once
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

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"ramone-worker: evaluates tasks assigned by a ramone-coordinator over DDS"};
  CommandLine c;
  AddOptions(&app, &c);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  if (!(c.progress_s >= 0.1 && c.progress_s <= 86400.0)) {  // NaN passes CLI::Range
    spdlog::error("--progress-seconds: must be within [0.1, 86400], got {}", c.progress_s);
    return 2;
  }

  // SIGINT/SIGTERM go to one thread that shuts the service down (blocked in all
  // others, including the ones DDS and the operator console start).
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  ramone::pb::BackendKind kind = ramone::pb::BACKEND_ANALYTIC;
  ramone::worker::BackendFactory factory;
  std::string worker_id;
  try {
    if (c.backend_name == "robot") {
      // Built (and connected) before the service starts.
      factory = RobotFactory(RobotOptions(c));
      kind = ramone::pb::BACKEND_ROBOT;
    } else {
      // The same factory as the coordinator's in-process evaluation, so results do not depend
      // on where they ran.
      kind = c.backend_name == "analytic" ? ramone::pb::BACKEND_ANALYTIC : ramone::pb::BACKEND_SIM;
      factory = ramone::worker::MakeBackendFactory(kind);
    }
    worker_id = WorkerId(c);
  } catch (const std::invalid_argument& e) {  // a bad command line
    spdlog::error("{}", e.what());
    return 2;
  } catch (const std::exception& e) {  // the robot cannot be reached
    spdlog::error("{}", e.what());
    return 1;
  }
  return Serve(c, worker_id, kind, factory, signals);
}

#include "coordinator/worker_spawner.h"

#include <signal.h>
#include <spdlog/spdlog.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <thread>

namespace ramone::coordinator {

WorkerSpawner::~WorkerSpawner() { StopAll(); }

void WorkerSpawner::Spawn(int n, const std::string& worker, const std::vector<std::string>& args,
                          const std::string& id_prefix) {
  const pid_t parent = getpid();
  for (int k = 0; k < n; ++k) {
    std::vector<std::string> argv_s = {worker};
    argv_s.insert(argv_s.end(), args.begin(), args.end());
    argv_s.push_back("--id");
    argv_s.push_back(id_prefix + "-" + std::to_string(k));
    std::vector<char*> argv;
    for (auto& s : argv_s) argv.push_back(s.data());
    argv.push_back(nullptr);

    const pid_t pid = fork();
    if (pid < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
    if (pid == 0) {
      // Child: die with the parent, even when it is SIGKILLed; unblock what the parent blocked.
      prctl(PR_SET_PDEATHSIG, SIGTERM);
      if (getppid() != parent) _exit(1);
      sigset_t none;
      sigemptyset(&none);
      sigprocmask(SIG_SETMASK, &none, nullptr);
      execv(argv[0], argv.data());
      _exit(127);
    }
    pids_.push_back(pid);
    spdlog::info("spawned worker {} (pid {})", argv_s.back(), pid);
  }
}

std::vector<std::pair<pid_t, int>> WorkerSpawner::Reap() {
  std::vector<std::pair<pid_t, int>> gone;
  for (pid_t pid : pids_) {
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid) {
      gone.emplace_back(pid, WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status));
    }
  }
  for (const auto& [pid, code] : gone) std::erase(pids_, pid);
  return gone;
}

void WorkerSpawner::StopAll() {
  for (pid_t pid : pids_) kill(pid, SIGTERM);
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(3);
  while (!pids_.empty() && std::chrono::steady_clock::now() < until) {
    Reap();
    if (!pids_.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  for (pid_t pid : pids_) {
    spdlog::warn("worker pid {} ignored SIGTERM, killing it", pid);
    kill(pid, SIGKILL);
    waitpid(pid, nullptr, 0);
  }
  pids_.clear();
}

std::string WorkerBinaryNextToThisExecutable() {
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("cannot read /proc/self/exe: " + ec.message());
  return (exe.parent_path() / "ramone-worker").string();
}

}  // namespace ramone::coordinator

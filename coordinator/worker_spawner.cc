#include "coordinator/worker_spawner.h"

#include <poll.h>
#include <signal.h>
#include <spdlog/spdlog.h>
#include <sys/eventfd.h>
#include <sys/prctl.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <thread>

namespace ramone::coordinator {

namespace {

// pidfd_open(2) (Linux 5.3); called directly, as glibc 2.36's declaration is not C++-linkable.
int PidfdOpen(pid_t pid) { return static_cast<int>(syscall(SYS_pidfd_open, pid, 0)); }

}  // namespace

WorkerSpawner::~WorkerSpawner() {
  StopAll();
  if (!watcher_.joinable()) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  const uint64_t one = 1;
  if (write(wake_fd_, &one, sizeof one) != sizeof one) {
    spdlog::error("worker spawner: cannot wake its watcher: {}", std::strerror(errno));
  }
  watcher_.join();
  close(wake_fd_);
  for (int fd : new_pidfds_) close(fd);
}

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
    // A pidfd of a child that already exited (a zombie until reaped) is readable at once.
    const int pidfd = PidfdOpen(pid);
    if (pidfd < 0) {
      spdlog::warn("worker spawner: pidfd_open({}) failed ({}): its exit is seen at the next Reap",
                   pid, std::strerror(errno));
      continue;
    }
    Watch(pidfd);
  }
}

void WorkerSpawner::Watch(int pidfd) {
  if (!watcher_.joinable()) {
    wake_fd_ = eventfd(0, EFD_CLOEXEC);
    if (wake_fd_ < 0) {
      close(pidfd);
      throw std::runtime_error(std::string("eventfd: ") + std::strerror(errno));
    }
    watcher_ = std::thread([this] { WatchLoop(); });
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    new_pidfds_.push_back(pidfd);
  }
  const uint64_t one = 1;
  if (write(wake_fd_, &one, sizeof one) != sizeof one) {
    spdlog::error("worker spawner: cannot wake its watcher: {}", std::strerror(errno));
  }
}

void WorkerSpawner::WatchLoop() {
  std::vector<int> pidfds;  // owned here
  std::vector<pollfd> polled;
  for (;;) {
    polled.assign(1, pollfd{wake_fd_, POLLIN, 0});
    for (int fd : pidfds) polled.push_back(pollfd{fd, POLLIN, 0});
    if (poll(polled.data(), polled.size(), -1) < 0) {
      if (errno == EINTR) continue;
      spdlog::error("worker spawner: poll failed ({}): exits are seen at the next Reap only",
                    std::strerror(errno));
      break;
    }
    // New children to watch, or the destructor's stop.
    if (polled[0].revents != 0) {
      uint64_t count = 0;
      if (read(wake_fd_, &count, sizeof count) < 0 && errno != EAGAIN) {
        spdlog::error("worker spawner: reading its eventfd failed: {}", std::strerror(errno));
      }
      std::lock_guard<std::mutex> lock(mutex_);
      if (stopping_) break;
      pidfds.insert(pidfds.end(), new_pidfds_.begin(), new_pidfds_.end());
      new_pidfds_.clear();
    }
    // A readable pidfd: that child exited. Each is reported once, then closed.
    uint64_t exited = 0;
    for (size_t k = 1; k < polled.size(); ++k) {
      if (polled[k].revents == 0) continue;
      close(polled[k].fd);
      std::erase(pidfds, polled[k].fd);
      ++exited;
    }
    if (exited == 0) continue;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      exits_seen_ += exited;
    }
    std::lock_guard<std::mutex> lock(callback_mutex_);
    for (uint64_t k = 0; k < exited && on_exit_; ++k) on_exit_();
  }
  for (int fd : pidfds) close(fd);
}

void WorkerSpawner::OnExit(std::function<void()> callback) {
  std::lock_guard<std::mutex> lock(callback_mutex_);
  on_exit_ = std::move(callback);
}

uint64_t WorkerSpawner::exits_seen() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return exits_seen_;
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

#pragma once

#include <sys/types.h>

#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace ramone::coordinator {

// Starts local ramone-worker processes that die with the process that started
// them: each child gets PR_SET_PDEATHSIG = SIGTERM, so even a SIGKILLed parent
// takes its workers along (they shut down cleanly on SIGTERM). The destructor
// sends SIGTERM to the children still running, waits up to 3 s, then SIGKILLs.
//
// Spawn(n, ...) runs `worker` with `args` plus "--id <prefix>-<k>" for k in 0..n-1.
// Throws std::runtime_error when fork or exec fails (an exec failure shows as a
// child that exits at once with status 127).
//
// Exits are watched, not polled: a watcher thread holds a pidfd of every child and calls the
// OnExit callback the moment one exits (killed or not, before or after it joined DDS), so
// that a waiting DdsEvaluator (DdsEvaluator::Waker) reaps it at once.
class WorkerSpawner {
 public:
  WorkerSpawner() = default;
  ~WorkerSpawner();
  WorkerSpawner(const WorkerSpawner&) = delete;
  WorkerSpawner& operator=(const WorkerSpawner&) = delete;

  void Spawn(int n, const std::string& worker, const std::vector<std::string>& args,
             const std::string& id_prefix);
  // Children that have exited since the last call (reaped), with their exit codes.
  std::vector<std::pair<pid_t, int>> Reap();
  const std::vector<pid_t>& pids() const { return pids_; }
  // Sends SIGTERM to all running children and waits for them (then SIGKILL after 3 s).
  void StopAll();
  // Called from the watcher thread, once per child, when a spawned child has exited (it is
  // left for Reap() to reap). Replaces the previous callback; an empty one stops the calls.
  // Once OnExit returns, the previous callback is no longer running and is never called again.
  void OnExit(std::function<void()> callback);
  // Child exits the watcher has seen (each child once).
  uint64_t exits_seen() const;

 private:
  void Watch(int pidfd);
  void WatchLoop();

  std::vector<pid_t> pids_;
  // Shared with the watcher thread.
  std::mutex callback_mutex_;  // held while on_exit_ runs or is replaced
  std::function<void()> on_exit_;
  mutable std::mutex mutex_;
  std::vector<int> new_pidfds_;  // handed to the watcher, which owns and closes them
  uint64_t exits_seen_ = 0;
  bool stopping_ = false;
  int wake_fd_ = -1;  // eventfd: new pidfds, or stop
  std::thread watcher_;
};

// <directory of this executable>/ramone-worker.
std::string WorkerBinaryNextToThisExecutable();

}  // namespace ramone::coordinator

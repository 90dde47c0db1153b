#pragma once

#include <sys/types.h>

#include <string>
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

 private:
  std::vector<pid_t> pids_;
};

// <directory of this executable>/ramone-worker.
std::string WorkerBinaryNextToThisExecutable();

}  // namespace ramone::coordinator

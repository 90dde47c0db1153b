#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <mutex>
#include <string>
#include <thread>

namespace ramone::robot {

// The operator's terminal for the robot backend. A thread reads lines from `in`:
//   - while a trial runs (SetTrialRunning(true)), any line, an empty one (Enter) included, is
//     the emergency-stop key: it sets *estop;
//   - otherwise a line answers the confirmation Confirm() is waiting for ("y" or an empty
//     line: start; anything else: decline).
// Confirm prints the instructions and the question to `out` and waits for the answer; it
// returns false at end of input. The stop flag is also what the SIGINT/SIGUSR1 handler sets.
class OperatorConsole {
 public:
  OperatorConsole(std::FILE* in, std::FILE* out, std::atomic<bool>* estop);
  ~OperatorConsole();  // the reader thread is detached if still blocked in a read
  OperatorConsole(const OperatorConsole&) = delete;
  OperatorConsole& operator=(const OperatorConsole&) = delete;

  bool Confirm(const std::string& instructions);
  void SetTrialRunning(bool running) { trial_running_ = running; }

 private:
  void ReadLoop();
  std::FILE* in_;
  std::FILE* out_;
  std::atomic<bool>* estop_;
  std::atomic<bool> trial_running_{false};
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<std::string> answers_;
  bool eof_ = false;
  std::thread reader_;
};

}  // namespace ramone::robot

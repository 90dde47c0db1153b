#include "worker/robot/operator_console.h"

namespace ramone::robot {

OperatorConsole::OperatorConsole(std::FILE* in, std::FILE* out, std::atomic<bool>* estop)
    : in_(in), out_(out), estop_(estop), reader_([this] { ReadLoop(); }) {}

OperatorConsole::~OperatorConsole() {
  // A thread blocked in fgets cannot be woken portably; it holds no resources of ours beyond
  // this object's members, so it is detached only at process end (the console lives in main).
  reader_.detach();
}

void OperatorConsole::ReadLoop() {
  char line[256];
  while (std::fgets(line, sizeof(line), in_) != nullptr) {
    std::string s(line);
    while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
    if (trial_running_) {
      estop_->store(true);
      std::fprintf(out_, "EMERGENCY STOP (key)\n");
      std::fflush(out_);
      continue;
    }
    std::lock_guard<std::mutex> lock(mutex_);
    answers_.push_back(s);
    cv_.notify_all();
  }
  std::lock_guard<std::mutex> lock(mutex_);
  eof_ = true;
  cv_.notify_all();
}

bool OperatorConsole::Confirm(const std::string& instructions) {
  std::fprintf(out_,
               "%s\nDuring the trial, Enter (any key and Enter) is the emergency stop.\n"
               "Start this trial? [Y/n] ",
               instructions.c_str());
  std::fflush(out_);
  std::unique_lock<std::mutex> lock(mutex_);
  answers_.clear();
  cv_.wait(lock, [&] { return !answers_.empty() || eof_; });
  if (answers_.empty()) return false;
  const std::string a = answers_.front();
  answers_.pop_front();
  return a.empty() || a == "y" || a == "Y" || a == "yes";
}

}  // namespace ramone::robot

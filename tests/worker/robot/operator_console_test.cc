#include "worker/robot/operator_console.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <thread>

namespace ramone::robot {
namespace {

// A console on a pipe: answers before a trial confirm or decline it; any line during a trial
// is the emergency stop; end of input declines.
TEST(OperatorConsoleTest, ConfirmsDeclinesAndStops) {
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  std::FILE* in = fdopen(fds[0], "r");
  std::FILE* out = std::tmpfile();
  std::atomic<bool> estop{false};
  {
    OperatorConsole console(in, out, &estop);
    std::thread typist([&] {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      ASSERT_EQ(write(fds[1], "y\n", 2), 2);
    });
    EXPECT_TRUE(console.Confirm("trial 1"));
    typist.join();
    std::thread typist2([&] {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      ASSERT_EQ(write(fds[1], "n\n", 2), 2);
    });
    EXPECT_FALSE(console.Confirm("trial 2"));
    typist2.join();
    console.SetTrialRunning(true);
    ASSERT_EQ(write(fds[1], "\n", 1), 1);
    for (int i = 0; i < 200 && !estop; ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    EXPECT_TRUE(estop);
    console.SetTrialRunning(false);
    close(fds[1]);
    EXPECT_FALSE(console.Confirm("trial 3"));  // end of input
  }
  std::fclose(out);
}

}  // namespace
}  // namespace ramone::robot

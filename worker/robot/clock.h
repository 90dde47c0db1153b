#pragma once

#include <cstdint>

namespace ramone::robot {

// CLOCK_MONOTONIC in ns.
std::int64_t MonotonicNs();
// Sleeps until the absolute CLOCK_MONOTONIC time deadline_ns (clock_nanosleep with
// TIMER_ABSTIME, resumed after signals); returns at once when it has passed.
void SleepUntilNs(std::int64_t deadline_ns);
// Puts the calling thread under SCHED_FIFO at `priority` (1..99) when the process may (root
// or CAP_SYS_NICE); returns false and leaves the thread as it was otherwise. Control loops
// sleep most of each period, so they cannot starve the machine.
bool TryRealtimePriority(int priority);

}  // namespace ramone::robot

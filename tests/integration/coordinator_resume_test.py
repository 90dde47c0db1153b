"""The coordinator SIGKILLed mid-run and restarted with --resume: the same results.json as an
uninterrupted run, and evaluations.csv without a lost or doubled evaluation. Its spawned
workers die with it."""
import os
import signal
import sys
import time

from harness import check, main


def alive(pid):
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().split(")")[1].split()[0] != "Z"
    except FileNotFoundError:
        return False


def worker_pids(log):
    return [int(l.split("(pid ")[1].rstrip(")")) for l in log.splitlines() if "spawned worker" in l]


def test(env):
    ref_json, ref_csv = env.reference()
    coord = env.start(env.coordinator_args("run", "--spawn-workers", "2"), "run.log")
    env.wait_rows("run", 5000)
    os.kill(coord.pid, signal.SIGKILL)
    coord.wait()
    rows_at_kill = env.csv_rows("run")
    check(rows_at_kill < ref_csv.count(b"\n") - 1, "the run finished before it was killed")

    # The spawned workers follow their coordinator.
    pids = worker_pids(env.log("run.log"))
    check(len(pids) == 2, "no spawned worker pids in the log")
    until = time.time() + 5
    while any(alive(p) for p in pids) and time.time() < until:
        time.sleep(0.05)
    check(not any(alive(p) for p in pids), "spawned workers outlived a SIGKILLed coordinator")

    resumed = env.start([env.coordinator, "--resume", env.path("run"), "--domain",
                         str(env.domain), "--spawn-workers", "2"], "resume.log")
    check(resumed.wait(timeout=120) == 0, "resumed run failed:\n" + env.log("resume.log"))
    check("resuming" in env.log("resume.log"), "the second run did not resume")
    csv = env.read("run", "evaluations.csv")
    lines = csv.splitlines()
    keys = [tuple(l.split(b",")[:4]) for l in lines[1:]]
    check(len(keys) == len(set(keys)), "an evaluation appears twice in evaluations.csv")
    check(csv == ref_csv, "evaluations.csv differs from the uninterrupted run")
    check(env.read("run", "results.json") == ref_json, "results.json differs after --resume")
    print(f"killed at {rows_at_kill} of {len(lines) - 1} evaluations; resumed: identical")


if __name__ == "__main__":
    main(test, sys.argv)

"""Two of three workers SIGKILLed mid-run, and a worker that hangs (SIGSTOP) mid-run: the run
completes with the results of an undisturbed run."""
import os
import signal
import sys

from harness import check, final_counts, main

JOB_ID = "analytic-rosenbrock"


def killed(env, ref_json, ref_csv):
    workers = [env.start_worker(f"k{i}", JOB_ID) for i in range(3)]
    coord = env.start(env.coordinator_args("killed", "--min-workers", "3"), "killed.log")
    env.wait_rows("killed", 1500)
    for w in workers[:2]:
        os.kill(w.pid, signal.SIGKILL)
    check(coord.wait(timeout=120) == 0, "coordinator failed:\n" + env.log("killed.log"))
    log = env.log("killed.log")
    counts = final_counts(log)
    check(counts["workers lost"] == 2, f"expected 2 lost workers: {counts}")
    check(counts["reassigned"] >= 1, f"the killed workers' tasks were not reassigned: {counts}")
    check(env.read("killed", "results.json") == ref_json, "results.json differs after SIGKILLs")
    check(env.read("killed", "evaluations.csv") == ref_csv, "evaluations.csv differs after SIGKILLs")
    print(f"two of three killed: identical; {counts}")
    workers[2].terminate()
    workers[2].wait(timeout=10)


def hung(env, ref_json, ref_csv):
    workers = [env.start_worker(f"h{i}", JOB_ID) for i in range(2)]
    coord = env.start(env.coordinator_args("hung", "--min-workers", "2"), "hung.log")
    env.wait_rows("hung", 1500)
    os.kill(workers[0].pid, signal.SIGSTOP)
    check(coord.wait(timeout=120) == 0, "coordinator failed:\n" + env.log("hung.log"))
    counts = final_counts(env.log("hung.log"))
    check(counts["workers lost"] >= 1, f"the stopped worker was not noticed: {counts}")
    check(env.read("hung", "results.json") == ref_json, "results.json differs with a hung worker")
    check(env.read("hung", "evaluations.csv") == ref_csv,
          "evaluations.csv differs with a hung worker")
    print(f"one of two hung: identical; {counts}")
    os.kill(workers[0].pid, signal.SIGCONT)
    for w in workers:
        w.terminate()
        w.wait(timeout=10)


def test(env):
    ref_json, ref_csv = env.reference()
    killed(env, ref_json, ref_csv)
    hung(env, ref_json, ref_csv)


if __name__ == "__main__":
    main(test, sys.argv)

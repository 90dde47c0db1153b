"""Garbage on the task, result and status topics, results for tasks that do not exist, results
of another job, and a worker of another job on the same domain: the run is unaffected and the
coordinator's log counts what it dropped."""
import sys

from harness import check, final_counts, main

JOB_ID = "analytic-rosenbrock"


def test(env):
    ref_json, ref_csv = env.reference()
    other = env.start_worker("other-job-worker", "another-job")
    intruder = env.start([env.intruder, "--domain", str(env.domain), "--job", JOB_ID,
                          "--seconds", "30"], "intruder.log")
    log = env.run_coordinator("noisy", "--spawn-workers", "2")
    intruder.kill()
    intruder.wait()
    other.terminate()
    check(other.wait(timeout=10) == 0, "the other job's worker did not shut down cleanly")

    check(env.read("noisy", "results.json") == ref_json, "results.json differs under noise")
    check(env.read("noisy", "evaluations.csv") == ref_csv, "evaluations.csv differs under noise")
    counts = final_counts(log)
    check(counts["malformed"] > 0, f"no malformed samples counted: {counts}")
    check(counts["unknown"] > 0, f"no unknown-task results counted: {counts}")
    check(counts["foreign"] > 0, f"no other-job results counted: {counts}")
    check(counts["live workers"] == 2, f"the other job's worker was counted: {counts}")
    check("malformed result" in log and "unknown task" in log, "drops are not logged one by one")
    other_log = env.log("worker-other-job-worker.log")
    check("shut down after 0 result(s)" in other_log, "the other job's worker got tasks")
    # The spawned workers saw the garbage tasks and dropped them.
    check("dropped a task from the wire" in log, "garbage tasks did not reach the workers")
    print(f"noise: identical; {counts}")


if __name__ == "__main__":
    main(test, sys.argv)

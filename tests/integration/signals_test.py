"""SIGINT and SIGTERM stop a coordinator at a checkpoint: exit 130 / 143 with its final counts,
and --resume then finishes with the files of an uninterrupted run. A worker says when its
coordinator goes away and logs its progress."""
import os
import signal
import sys
import time

from harness import check, main

JOB_ID = "analytic-rosenbrock"


def wait_for(pred, timeout, what):
    until = time.time() + timeout
    while not pred():
        check(time.time() < until, f"timed out waiting for {what}")
        time.sleep(0.05)


def over_dds(env, sig, ref_json, ref_csv):
    out = f"dds{int(sig)}"
    worker = env.start_worker(f"w{int(sig)}", JOB_ID, "--progress-seconds", "0.5")
    coord = env.start(env.coordinator_args(out, "--min-workers", "1"), out + ".log")
    env.wait_rows(out, 800)
    coord.send_signal(sig)
    rc = coord.wait(timeout=30)
    log = env.log(out + ".log")
    check(rc == 128 + int(sig), f"{sig.name}: exit {rc}, expected {128 + int(sig)}:\n{log[-2000:]}")
    check("final counts:" in log and "dds: final counts:" in log, f"{sig.name}: no final counts")
    check(os.path.exists(env.path(out, "checkpoint.pb")), "no checkpoint after the signal")
    rows = env.csv_rows(out)
    # The worker notices that its coordinator went away, and has logged its progress.
    wlog = f"worker-w{int(sig)}.log"
    # The run can be shorter than one progress period: the line may come after the notice.
    wait_for(lambda: "coordinator gone" in env.log(wlog), 15, "the worker to notice")
    wait_for(lambda: "progress:" in env.log(wlog) and "results served" in env.log(wlog), 15,
             "the worker's progress line")
    resumed = env.start([env.coordinator, "--resume", env.path(out), "--domain", str(env.domain),
                         "--min-workers", "1", "--task-timeout", "5"], out + "-resume.log")
    check(resumed.wait(timeout=120) == 0, "resume failed:\n" + env.log(out + "-resume.log"))
    check(env.read(out, "results.json") == ref_json, f"{sig.name}: results.json differs")
    check(env.read(out, "evaluations.csv") == ref_csv, f"{sig.name}: evaluations.csv differs")
    # After the first coordinator went (the resumed one may be gone again by now).
    check("coordinator found" in env.log(wlog).split("coordinator gone", 1)[1],
          "the worker did not announce itself to the next coordinator")
    print(f"{sig.name} over DDS: exit {rc} at {rows} rows, resumed to identical files")
    worker.terminate()
    worker.wait(timeout=10)


def in_process(env):
    """A long in-process run: the running generation is finished and checkpointed."""
    job = env.path("long.textproto")
    with open(job, "w") as f:
        f.write('job_id: "long" objective: OBJECTIVE_RASTRIGIN speeds: [0.4, 0.5] '
                'search { initial: [1, 2, 3, 4] lower: [-5, -5, -5, -5] upper: [5, 5, 5, 5] '
                'transform: TRANSFORM_LINEAR } cmaes { lambda: 200 } '
                'stop { max_evaluations: 100000000 tol_fun: 0 tol_x: 0 stagnation: false }\n')
    args = [env.coordinator, "--config", job, "--out", env.path("long"), "--local-threads", "1"]
    coord = env.start(args, "long.log")
    env.wait_rows("long", 2000)
    coord.send_signal(signal.SIGTERM)
    rc = coord.wait(timeout=30)
    log = env.log("long.log")
    check(rc == 143, f"in-process SIGTERM: exit {rc}:\n{log[-2000:]}")
    check("final counts:" in log, "no final counts line")
    rows = env.csv_rows("long")
    check("stage 1/2" in log and "evaluations" in log and "left" in log,
          "the progress line lacks the stage, the evaluations or the time left")
    resumed = env.start([env.coordinator, "--resume", env.path("long"), "--local-threads", "1"],
                        "long-resume.log")
    wait_for(lambda: env.csv_rows("long") > rows + 1000, 60, "the resumed run to continue")
    resumed.send_signal(signal.SIGINT)
    rc = resumed.wait(timeout=30)
    check(rc == 130, f"in-process SIGINT: exit {rc}")
    check("resuming" in env.log("long-resume.log"), "the second run did not resume")
    print(f"in-process: SIGTERM 143 at {rows} rows, resumed, SIGINT 130")


def test(env):
    ref_json, ref_csv = env.reference()
    for sig in (signal.SIGINT, signal.SIGTERM):
        over_dds(env, sig, ref_json, ref_csv)
    in_process(env)


if __name__ == "__main__":
    main(test, sys.argv)

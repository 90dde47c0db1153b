"""Peers that misbehave, before authentication: 64 fake workers that take tasks and never answer
(the run finishes with the undisturbed run's files), a flood of distinct fake worker ids (the
coordinator keeps running with bounded memory and the run finishes with the same files), and a
worker whose backend cannot serve the job (exit 1 naming the live backends)."""
import sys
import time

from harness import check, final_counts, main

JOB_ID = "analytic-rosenbrock"


def peak_rss_mb(proc, sample):
    """Samples /proc/PID/status VmRSS into sample[0] (MB) until proc ends."""
    while proc.poll() is None:
        try:
            with open(f"/proc/{proc.pid}/status") as f:
                for line in f:
                    if line.startswith("VmRSS:"):
                        sample[0] = max(sample[0], int(line.split()[1]) / 1024)
        except FileNotFoundError:
            break
        time.sleep(0.05)


def flood(env, ref_json, ref_csv):
    """Statuses under 50,000 distinct ids for 20 s, from one writer, while a real worker serves.
    The coordinator keeps running with bounded memory and the run finishes with the undisturbed
    run's files: past its first few ids, the writer's statuses are dropped before the status
    reader keeps them (over quota), so the flood neither grows the reader nor reaches the table."""
    intruder = env.start([env.intruder, "--domain", str(env.domain), "--job", JOB_ID,
                          "--seconds", "20", "--flood-ids", "50000"], "flood-intruder.log")
    time.sleep(1)  # the flood is under way before the real worker announces itself
    worker = env.start_worker("real-f", JOB_ID)
    coord = env.start(env.coordinator_args("flood", "--min-workers", "1", "--worker-wait", "10"),
                      "flood.log")
    peak = [0.0]
    peak_rss_mb(coord, peak)
    rc = coord.wait(timeout=240)
    intruder.kill()
    intruder.wait()
    log = env.log("flood.log")
    check(rc == 0, f"coordinator under a flood of ids exited {rc}:\n" + log[-3000:])
    counts = final_counts(log)
    check(counts.get("over quota", 0) > 1000, f"the flood's ids were not dropped: {counts}")
    # The flood sent far more ids than the reader may keep. (Before the table was bounded,
    # 16,000 ids took the coordinator from 13 to 142 MB and then killed it.)
    check(peak[0] < 60, f"coordinator peak RSS {peak[0]:.0f} MB under a flood of ids")
    check(env.read("flood", "results.json") == ref_json, "results.json differs under a flood")
    check(env.read("flood", "evaluations.csv") == ref_csv, "evaluations.csv differs under a flood")
    print(f"flood of ids: identical results, peak RSS {peak[0]:.0f} MB; {counts}")
    worker.terminate()
    worker.wait(timeout=10)


def fakes(env, ref_json, ref_csv):
    intruder = env.start([env.intruder, "--domain", str(env.domain), "--job", JOB_ID,
                          "--seconds", "300", "--fake-workers", "64"], "fakes-intruder.log")
    time.sleep(1)  # the fakes are live before the real worker: they get the first tasks
    worker = env.start_worker("real-k", JOB_ID)
    # The run starts once all 65 are live, so that the fakes do hold tasks (ids from one
    # participant are admitted a few per wake-up).
    args = env.coordinator_args("fakes", "--min-workers", "65")
    args[args.index("--task-timeout") + 1] = "1"
    coord = env.start(args, "fakes.log")
    rc = coord.wait(timeout=240)
    intruder.kill()
    intruder.wait()
    check(rc == 0, f"coordinator with 64 fake workers exited {rc}:\n" + env.log("fakes.log")[-3000:])
    counts = final_counts(env.log("fakes.log"))
    # The fakes get speculative copies only (the real worker answered), which delay nothing.
    check(counts.get("live workers", 0) >= 65, f"the fakes were not live: {counts}")
    check(env.read("fakes", "results.json") == ref_json, "results.json differs with 64 fakes")
    check(env.read("fakes", "evaluations.csv") == ref_csv, "evaluations.csv differs with 64 fakes")
    print(f"64 never-answering workers: identical results; {counts}")
    worker.terminate()
    worker.wait(timeout=10)


def wrong_backend(env):
    """An analytic worker for an episode job: exit 1 after the worker wait, naming what is live."""
    worker = env.start_worker("wrong", "sim-job")
    job = env.path("episode.textproto")
    with open(job, "w") as f:
        f.write('job_id: "sim-job" speeds: [0.4] stop { max_evaluations: 8 }\n')
    t0 = time.time()
    coord = env.start([env.coordinator, "--config", job, "--out", env.path("wrong"), "--domain",
                       str(env.domain), "--min-workers", "1", "--worker-wait", "4"], "wrong.log")
    rc = coord.wait(timeout=60)
    log = env.log("wrong.log")
    check(rc == 1, f"expected exit 1 with only an analytic worker, got {rc}:\n{log}")
    check("BACKEND_ANALYTIC" in log and "OBJECTIVE_EPISODE" in log,
          "the refusal does not say what is live and what is needed:\n" + log)
    print(f"analytic worker for an episode job: exit 1 after {time.time() - t0:.1f} s")
    worker.terminate()
    worker.wait(timeout=10)


def test(env):
    ref_json, ref_csv = env.reference()
    wrong_backend(env)
    fakes(env, ref_json, ref_csv)
    flood(env, ref_json, ref_csv)


if __name__ == "__main__":
    main(test, sys.argv)

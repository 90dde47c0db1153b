"""Robust evaluation over DDS: every (candidate, scenario) is its own task. results.json and
evaluations.csv are bit-identical to the in-process run with 1 and 2 sim workers, when one of
two workers is SIGKILLed mid-run, and when the coordinator is SIGKILLed and resumed."""
import os
import signal
import sys

from harness import check, final_counts, main

JOB_ID = "robust-short"


def test(env):
    env.job = os.path.join(os.path.dirname(os.path.abspath(__file__)), "robust-short.textproto")
    ref_json, ref_csv = env.reference()
    check(b"robustness" in env.read("ref", "config.textproto"), "not a robust job")
    rows = ref_csv.decode().splitlines()
    header = rows[0].split(",")
    scen = header.index("scenario")
    kinds = [r.split(",")[1] for r in rows[1:]]
    # 4 candidates x 3 scenarios per generation, the incumbent on the second generation's set.
    check(kinds.count("cma") == 2 * 4 * 3, f"expected 24 cma rows, got {kinds.count('cma')}")
    check(kinds.count("incumbent") == 3, "the incumbent was not evaluated on generation 1's set")
    check(kinds.count("validation") == 2 * 4, "expected 8 validation rows")
    check({r.split(",")[scen] for r in rows[1:] if r.split(",")[1] == "cma"} == {"0", "1", "2"},
          "scenario indices of the cma rows are not 0..2")
    check(b'"robust"' in ref_json and b'"hand_validation"' in ref_json, "no robust results")

    for n in (1, 2):
        log = env.run_coordinator(f"sim{n}", "--spawn-workers", str(n))
        check(env.read(f"sim{n}", "results.json") == ref_json,
              f"results.json differs with {n} sim workers")
        check(env.read(f"sim{n}", "evaluations.csv") == ref_csv,
              f"evaluations.csv differs with {n} sim workers")
        print(f"{n} sim worker(s): identical; {final_counts(log)}")

    # One of two workers killed mid-run.
    counts = env.disturbed_run("killed", (ref_json, ref_csv), JOB_ID, workers=2, disturbed=1,
                               rows=10, sig=signal.SIGKILL, backend="sim", timeout=240)
    print(f"one of two killed: identical; {counts}")

    # The coordinator killed after the first generation and resumed.
    coord = env.start(env.coordinator_args("run", "--spawn-workers", "2"), "run.log")
    env.wait_rows("run", 20)
    os.kill(coord.pid, signal.SIGKILL)
    coord.wait()
    at_kill = env.csv_rows("run")
    check(at_kill < len(rows) - 1, "the run finished before it was killed")
    resumed = env.start([env.coordinator, "--resume", env.path("run"), "--domain",
                         str(env.domain), "--spawn-workers", "2"], "resume.log")
    check(resumed.wait(timeout=240) == 0, "resumed run failed:\n" + env.log("resume.log"))
    check(env.read("run", "evaluations.csv") == ref_csv, "evaluations.csv differs after --resume")
    check(env.read("run", "results.json") == ref_json, "results.json differs after --resume")
    print(f"coordinator killed at {at_kill} of {len(rows) - 1} rows; resumed: identical")


if __name__ == "__main__":
    main(test, sys.argv)

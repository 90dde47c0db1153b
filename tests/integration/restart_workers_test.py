"""A stage that restarts (JobConfig.restart) on sim workers over DDS: results.json and
evaluations.csv bit-identical to the in-process run with 1 and 2 workers, and after the
coordinator is SIGKILLed in the restarted search and resumed."""
import json
import os
import signal
import sys

from harness import check, main


def test(env):
    env.job = os.path.join(os.path.dirname(os.path.abspath(__file__)), "restart-short.textproto")
    ref_json, ref_csv = env.reference()
    # The restart happened, where the job makes it happen.
    speed = json.loads(ref_json)["speeds"][0]
    restarts = speed.get("restarts", [])
    check(len(restarts) == 1, f"expected one restart, results.json has {restarts}")
    check(restarts[0]["generation"] == 2 and restarts[0]["lambda"] == 16,
          f"the restart is not after generation 2 with 16 candidates: {restarts[0]}")
    check(restarts[0]["origin"] == "search.initial", f"restarted from {restarts[0]['origin']}")
    check(speed["walking"], "the restarted stage does not walk")
    rows = ref_csv.decode().splitlines()[1:]
    check(sum(",restart,2,0," in r for r in rows) == 1, "no restart row in evaluations.csv")
    check(len(rows) == 2 + 16 + 1 + 96, f"{len(rows)} evaluations")
    for n in (1, 2):
        env.run_coordinator(f"sim{n}", "--spawn-workers", str(n))
        check(env.read(f"sim{n}", "results.json") == ref_json,
              f"results.json differs with {n} sim workers")
        check(env.read(f"sim{n}", "evaluations.csv") == ref_csv,
              f"evaluations.csv differs with {n} sim workers")
        print(f"{n} sim worker(s): identical")
    # Killed in the restarted search, resumed.
    coord = env.start(env.coordinator_args("run", "--spawn-workers", "2"), "run.log")
    env.wait_rows("run", 2 + 16 + 1 + 16)
    os.kill(coord.pid, signal.SIGKILL)
    coord.wait()
    at_kill = env.csv_rows("run")
    check(at_kill < len(rows), "the run finished before it was killed")
    resumed = env.start([env.coordinator, "--resume", env.path("run"), "--domain",
                         str(env.domain), "--spawn-workers", "2"], "resume.log")
    check(resumed.wait(timeout=120) == 0, "resumed run failed:\n" + env.log("resume.log"))
    check(env.read("run", "evaluations.csv") == ref_csv, "evaluations.csv differs after --resume")
    check(env.read("run", "results.json") == ref_json, "results.json differs after --resume")
    print(f"killed at {at_kill} of {len(rows)} evaluations; resumed: identical")


if __name__ == "__main__":
    main(test, sys.argv)

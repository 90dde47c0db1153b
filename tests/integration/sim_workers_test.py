"""Walking episodes on sim workers over DDS: results.json and evaluations.csv bit-identical to
the in-process run, with 1 and 2 workers."""
import os
import sys

from harness import check, final_counts, main


def test(env):
    env.job = os.path.join(os.path.dirname(os.path.abspath(__file__)), "sim-short.textproto")
    ref_json, ref_csv = env.reference()
    check(b"OBJECTIVE_EPISODE" in env.read("ref", "config.textproto"), "not an episode job")
    for n in (1, 2):
        log = env.run_coordinator(f"sim{n}", "--spawn-workers", str(n))
        check("BACKEND_SIM" in log, "the spawned workers are not sim workers")
        check(env.read(f"sim{n}", "results.json") == ref_json,
              f"results.json differs with {n} sim workers")
        check(env.read(f"sim{n}", "evaluations.csv") == ref_csv,
              f"evaluations.csv differs with {n} sim workers")
        print(f"{n} sim worker(s): identical; {final_counts(log)}")


if __name__ == "__main__":
    main(test, sys.argv)

"""32 spawned workers and the coordinator (33 DDS processes, one participant index each) on one
domain with the loopback config: all join, and the results are those of an in-process run."""
import sys

from harness import check, final_counts, main


def test(env):
    ref_json, ref_csv = env.reference()
    log = env.run_coordinator("w32", "--spawn-workers", "32")
    counts = final_counts(log)
    check(counts["live workers"] == 32, f"not all 32 workers joined: {counts}")
    check(env.read("w32", "results.json") == ref_json, "results.json differs with 32 workers")
    check(env.read("w32", "evaluations.csv") == ref_csv, "evaluations.csv differs with 32 workers")
    print(f"32 workers: identical; {counts}")


if __name__ == "__main__":
    main(test, sys.argv)

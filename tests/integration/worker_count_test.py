"""results.json and evaluations.csv are bit-identical with 1, 2 and 4 workers (and with 2
workers holding 64 tasks in flight per slot), and equal to an in-process run."""
import sys

from harness import check, final_counts, main


def test(env):
    ref_json, ref_csv = env.reference()
    for n, per_slot in ((1, 2), (2, 2), (4, 2), (2, 64)):
        name = f"w{n}-k{per_slot}"
        log = env.run_coordinator(name, "--spawn-workers", str(n), "--tasks-per-slot",
                                  str(per_slot))
        what = f"{n} workers, {per_slot} tasks per slot"
        check(env.read(name, "results.json") == ref_json, f"results.json differs with {what}")
        check(env.read(name, "evaluations.csv") == ref_csv, f"evaluations.csv differs with {what}")
        counts = final_counts(log)
        check(counts["live workers"] == n, f"{n} workers spawned, {counts} at the end")
        print(f"{what}: identical; {counts}")


if __name__ == "__main__":
    main(test, sys.argv)

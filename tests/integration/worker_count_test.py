"""results.json and evaluations.csv are bit-identical with 1, 2 and 4 workers, and equal to an
in-process run."""
import sys

from harness import check, final_counts, main


def test(env):
    ref_json, ref_csv = env.reference()
    for n in (1, 2, 4):
        log = env.run_coordinator(f"w{n}", "--spawn-workers", str(n))
        check(env.read(f"w{n}", "results.json") == ref_json, f"results.json differs with {n} workers")
        check(env.read(f"w{n}", "evaluations.csv") == ref_csv,
              f"evaluations.csv differs with {n} workers")
        counts = final_counts(log)
        check(counts["live workers"] == n, f"{n} workers spawned, {counts} at the end")
        print(f"{n} worker(s): identical; {counts}")


if __name__ == "__main__":
    main(test, sys.argv)

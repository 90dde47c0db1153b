#!/usr/bin/python3
"""scripts/validation-cases on the committed robust sweep at 0.2 m/s: the set it draws again is
the run's own validation set.

Its walking count must equal results.json's (56 of 64 at 0.2 m/s), each failing scenario gets a
row saying how it ended (its falls and stalls are results.json's falls), and the script exits 1 when results.json reports another count (a copy of the run with the
count changed) and 2 for a run without a validation.

Usage: validation_cases_test.py SOURCE_DIR BIN_DIR WORK_DIR
"""

import json
import os
import re
import shutil
import subprocess
import sys


def check(condition, message):
    if not condition:
        print(f"FAIL: {message}", file=sys.stderr)
        sys.exit(1)


def run(script, episode, run_dir, *extra):
    return subprocess.run([script, run_dir, "--speed", "0.2", "--episode", episode, "--jobs", "2",
                           *extra], capture_output=True, text=True)


def main():
    source, bin_dir, work = sys.argv[1:4]
    script = os.path.join(source, "scripts", "validation-cases")
    episode = os.path.join(bin_dir, "ramone-episode")
    robust = os.path.join(source, "docs", "robust-sweep")
    with open(os.path.join(robust, "results.json")) as f:
        results = json.load(f)
    reported = next(s for s in results["speeds"] if abs(s["speed"] - 0.2) < 1e-9)
    reported = reported["robust"]["validation"]
    walking, scenarios = reported["walking"], reported["scenarios"]
    check(walking < scenarios, "the committed run walks every scenario at 0.2 m/s: no failure")

    out = run(script, episode, robust)
    check(out.returncode == 0, f"validation-cases exited {out.returncode}: {out.stderr}")
    check(f"0.2 m/s: {walking}/{scenarios} walk (results.json: {walking}/{scenarios})"
          in out.stdout, f"the count is not results.json's:\n{out.stdout}")
    rows = [line for line in out.stdout.splitlines()
            if line.startswith("| ") and not line.startswith("| scenario")]
    check(len(rows) == scenarios - walking, f"{len(rows)} failure rows:\n{out.stdout}")
    # How each ended: a fall names the verdict's reason, a stall (a fall to the verdict) says so,
    # and together they are results.json's falls.
    ended = [r.split("|")[2].strip() for r in rows]
    forms = re.compile(r"(stalls at [0-9.]+ s|falls at [0-9.]+ s \(.+\)|too fast|too slow|"
                       r"\d+ steps|feet not alternating)$")
    check(all(forms.match(e) for e in ended), f"a result cell of no known form: {ended}")
    falls = sum(1 for e in ended if e.startswith(("falls", "stalls")))
    check(falls == reported["falls"],
          f"{falls} falls and stalls listed, results.json: {reported}")

    # A copy whose results.json reports one more walking scenario: exit 1, the difference named.
    copy = os.path.join(work, "robust-sweep-copy")
    shutil.rmtree(copy, ignore_errors=True)
    shutil.copytree(robust, copy, ignore=shutil.ignore_patterns("*.png", "*.gif", "*.html"))
    for s in results["speeds"]:
        if abs(s["speed"] - 0.2) < 1e-9:
            s["robust"]["validation"]["walking"] = walking + 1
    with open(os.path.join(copy, "results.json"), "w") as f:
        json.dump(results, f)
    different = run(script, episode, copy)
    check(different.returncode == 1, f"a different count exited {different.returncode}")
    check("DIFFERENT" in different.stdout, f"the difference is not named:\n{different.stdout}")

    # A development set: another seed's scenarios, counted but not compared (the copy's wrong
    # count does not matter), and the seed reaches every episode.
    dev = run(script, episode, copy, "--seed", "7", "--all")
    check(dev.returncode == 0, f"--seed 7 exited {dev.returncode}: {dev.stderr}")
    check("--validation-seed 7; not the held-out set's count" in dev.stdout,
          f"the development set is not named:\n{dev.stdout}")
    dev_rows = [line for line in dev.stdout.splitlines()
                if line.startswith("| ") and not line.startswith("| scenario")]
    all_rows = run(script, episode, robust, "--all").stdout.splitlines()
    check(len(dev_rows) == scenarios, f"{len(dev_rows)} rows with --all:\n{dev.stdout}")
    check(dev_rows != [r for r in all_rows if r.startswith("| ") and "scenario" not in r],
          "--seed 7 drew the run's own held-out set")

    paper = run(script, episode, os.path.join(source, "docs", "paper-sweep"))
    check(paper.returncode == 2, f"a run without validation exited {paper.returncode}")
    check("no speed with a validation" in paper.stderr, f"message: {paper.stderr}")
    print("ok")


if __name__ == "__main__":
    main()

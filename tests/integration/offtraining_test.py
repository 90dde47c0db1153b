#!/usr/bin/python3
"""scripts/offtraining on a two-speed run directory: the table a reader gets.

The run directory is written by hand: its "optimised" gains (all four at the box's soft end)
make the robot fall, the hand-tuned gains walk at 0.5 and 0.6 m/s. So the nominal row must
read 0/2 for the one and 2/2 for the other, every change of the script must have its row, and a
directory without results exits 2.

Usage: offtraining_test.py SOURCE_DIR BIN_DIR WORK_DIR
"""

import json
import os
import shutil
import subprocess
import sys


def check(condition, message):
    if not condition:
        print(f"FAIL: {message}", file=sys.stderr)
        sys.exit(1)


def main():
    source, bin_dir, work = sys.argv[1:4]
    script = os.path.join(source, "scripts", "offtraining")
    episode = os.path.join(bin_dir, "ramone-episode")
    run_dir = os.path.join(work, "two-speeds")
    shutil.rmtree(run_dir, ignore_errors=True)
    os.makedirs(run_dir)
    falling = {"k_fc": 0.005, "k_fp": 2.0, "k_hip": 5.0, "k_knee": 5.0}
    with open(os.path.join(run_dir, "results.json"), "w") as f:
        json.dump({"speeds": [{"speed": 0.5, "gains": falling}, {"speed": 0.6, "gains": falling}]},
                  f)
    with open(os.path.join(run_dir, "config.textproto"), "w") as f:
        f.write("job_id: \"t\"\nobjective: OBJECTIVE_EPISODE\nspeeds: [0.5, 0.6]\n"
                "episode {\n  duration_s: 7\n  start_push: 2.5\n"
                "  start_push_max_speed: 0.75\n}\n")

    out = subprocess.run([script, run_dir, "--episode", episode, "--jobs", "2", "--out",
                          os.path.join(work, "table.md")], capture_output=True, text=True)
    check(out.returncode == 0, f"offtraining exited {out.returncode}: {out.stderr}")
    rows = [line for line in out.stdout.splitlines() if line.startswith("| ") and "---" not in line]
    check(rows[0].startswith("| change | two-speeds: optimised | two-speeds: hand-tuned |"),
          f"header: {rows[0]}")
    labels = [r.split("|")[1].strip() for r in rows[1:]]
    for label in ("none", "main body mass +10 %", "ground stiffness x0.3", "friction mu = 0.6",
                  "integrator step 0.25 ms", "initial speed x0.8", "initial speed x1.2",
                  "30 s, nominal", "30 s from standing"):
        check(label in labels, f"no row for {label!r}: {labels}")
    none = rows[1 + labels.index("none")].split("|")
    check(none[2].strip() == "0/2 (not 0.5, 0.6)", f"falling gains, nominal: {none[2]!r}")
    check(none[3].strip() == "2/2", f"hand-tuned gains, nominal: {none[3]!r}")
    with open(os.path.join(work, "table.md")) as f:
        check(f.read() == out.stdout, "--out differs from what was printed")

    missing = subprocess.run([script, os.path.join(work, "no-such-run"), "--episode", episode],
                             capture_output=True, text=True)
    check(missing.returncode == 2, f"a missing run exited {missing.returncode}")
    check("no-such-run" in missing.stderr, f"the message does not name the run: {missing.stderr}")
    print("ok")


if __name__ == "__main__":
    main()

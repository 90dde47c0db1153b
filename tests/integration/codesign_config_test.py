#!/usr/bin/python3
"""scripts/codesign-config on a hand-written two-speed results.json: the stages' starts.

Without --design every stage starts at its speed's gains and the library's design (each scale
1); with --design at the results' design scales as well, in the order the template names its
parameters, a parameter the results did not search at 1. A speed the template does not list is
left out; --design on results without design scales or with a scale the template does not
name, and a template that already has speed_overrides, exit 2.

Usage: codesign_config_test.py SOURCE_DIR WORK_DIR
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


def starts(path):
    """speed -> the start list of each speed_overrides line of the config at path."""
    found = {}
    for m in re.finditer(r"speed_overrides \{ speed: ([0-9.]+) start: \[([^\]]*)\] \}",
                         open(path).read()):
        found[float(m.group(1))] = [float(v) for v in m.group(2).split(",")]
    return found


def main():
    source, work = sys.argv[1:3]
    script = os.path.join(source, "scripts", "codesign-config")
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    template = os.path.join(work, "template.textproto")
    with open(template, "w") as f:
        f.write('job_id: "t"\nspeeds: [0.2, 0.5]  # not 0.9\n'
                'codesign { parameters: ["step_length", "pitch", "start_push"] }\n')
    gains = {"k_fc": 0.1, "k_fp": 0.2, "k_hip": 120.0, "k_knee": 80.0}
    scales = {"pitch": 1.25, "step_length": 0.875}  # no start_push: not searched there
    results = os.path.join(work, "results.json")
    with open(results, "w") as f:
        json.dump({"speeds": [{"speed": s, "gains": gains, "design_scales": scales}
                              for s in (0.2, 0.5, 0.9)]}, f)

    def run(*extra):
        out_path = os.path.join(work, "out.textproto")
        if os.path.exists(out_path):
            os.remove(out_path)
        r = subprocess.run([script, "--from", results, "--template", template, "--out", out_path,
                            *extra], capture_output=True, text=True)
        return r, out_path

    r, out = run()
    check(r.returncode == 0, f"exit {r.returncode}: {r.stderr}")
    got = starts(out)
    check(sorted(got) == [0.2, 0.5], f"speeds written: {sorted(got)}")
    check(got[0.5] == [0.1, 0.2, 120.0, 80.0, 1.0, 1.0, 1.0], f"library design start: {got[0.5]}")

    r, out = run("--design")
    check(r.returncode == 0, f"--design: exit {r.returncode}: {r.stderr}")
    got = starts(out)
    check(got[0.2] == [0.1, 0.2, 120.0, 80.0, 0.875, 1.25, 1.0], f"--design start: {got[0.2]}")
    check("its best scales" in open(out).read(), "--design's comment does not say so")

    with open(results, "w") as f:
        json.dump({"speeds": [{"speed": 0.2, "gains": gains,
                               "design_scales": dict(scales, swing_leg_retraction=0.9)}]}, f)
    r, _ = run("--design")
    check(r.returncode == 2 and "swing_leg_retraction" in r.stderr,
          f"--design with a scale the template does not name: exit {r.returncode}: {r.stderr}")

    with open(results, "w") as f:
        json.dump({"speeds": [{"speed": 0.2, "gains": gains}]}, f)
    r, _ = run("--design")
    check(r.returncode == 2 and "design_scales" in r.stderr,
          f"--design without design scales: exit {r.returncode}: {r.stderr}")

    with open(template, "a") as f:
        f.write("speed_overrides { speed: 0.2 start: [1] }\n")
    r, _ = run()
    check(r.returncode == 2 and "speed_overrides" in r.stderr,
          f"a template with speed_overrides: exit {r.returncode}: {r.stderr}")
    print("codesign-config: starts from gains, from design scales, and its refusals")


if __name__ == "__main__":
    main()

"""Co-design over DDS: a two-speed tiny co-design job gives the in-process run's results.json and
evaluations.csv byte for byte with 2 sim workers; the gait library written from the run loads,
and ramone-episode on it with its recorded gains repeats the run's nominal episode exactly; bad
co-design configs and a bad library file exit 2 naming what is wrong."""
import json
import os
import subprocess
import sys

from harness import check, final_counts, main

HERE = os.path.dirname(os.path.abspath(__file__))


def run(args, timeout=120):
    p = subprocess.run(args, capture_output=True, timeout=timeout)
    return p.returncode, p.stdout.decode(), p.stderr.decode()


def test(env):
    env.job = os.path.join(HERE, "codesign-short.textproto")
    bindir = os.path.dirname(env.coordinator)
    ref_json, ref_csv = env.reference()
    rows = ref_csv.decode().splitlines()
    header = rows[0].split(",")
    check(header[6:12] == ["k_fc", "k_fp", "k_hip", "k_knee", "step_length_scale",
                           "pitch_scale"], f"csv header: {header}")
    kinds = [r.split(",")[1] for r in rows[1:]]
    # Per speed: 4 candidates x 2 scenarios, 2 x 2 validation, 2 standing, 12 sensitivity.
    check(kinds.count("cma") == 2 * 4 * 2, f"expected 16 cma rows, got {kinds.count('cma')}")
    check(kinds.count("standing") == 2 * 2, f"expected 4 standing rows, got {kinds.count('standing')}")
    check(kinds.count("sensitivity") == 2 * 12, "the +-5 % cases are not over all six coordinates")
    res = json.loads(ref_json)
    check(len(res["speeds"]) == 2, "two speeds expected")
    for s in res["speeds"]:
        check(set(s["design_scales"]) == {"step_length", "pitch"}, f"design_scales: {s}")
        names = {c["gain"] for c in s["robust"]["sensitivity"]}
        check(names == {"k_fc", "k_fp", "k_hip", "k_knee", "step_length", "pitch"}, str(names))
        check("standing" in s["robust"], "no standing validation")

    log = env.run_coordinator("sim2", "--spawn-workers", "2", timeout=240)
    check(env.read("sim2", "results.json") == ref_json, "results.json differs with 2 sim workers")
    check(env.read("sim2", "evaluations.csv") == ref_csv,
          "evaluations.csv differs with 2 sim workers")
    print(f"2 sim workers: identical; {final_counts(log)}")

    # The run's library: loads, and its 0.4 m/s gait with its gains is the run's nominal episode.
    lib = env.path("codesign.textproto")
    rc, _, err = run([os.path.join(bindir, "ramone-gait-library"), "--run", env.path("ref"),
                      "--out", lib])
    check(rc == 0, f"ramone-gait-library exited {rc}: {err}")
    rc, out, err = run([os.path.join(bindir, "ramone-episode"), "--gait-library", lib,
                        "--gains", "library", "--speed", "0.4", "--duration", "1.5"])
    check(rc == 0, f"ramone-episode --gait-library exited {rc}: {err}")
    episode = next(r.split(",") for r in rows[1:]
                   if r.split(",")[1] == "episode" and abs(float(r.split(",")[0]) - 0.4) < 1e-9
                   and r.split(",")[3] == "0")
    cost = float(episode[header.index("cost")])
    check(json.loads(out)["cost"] == cost,
          f"the library's episode costs {json.loads(out)['cost']}, the run's {cost}")
    print(f"library written and rerun: cost {cost} at 0.4 m/s")

    # A job that names the library file runs on it (its hash recorded).
    job = env.path("on-library.textproto")
    with open(job, "w") as f:
        f.write(f'job_id: "on-library" speeds: [0.4] stop {{ max_evaluations: 4 }} '
                f'cmaes {{ lambda: 4 }} episode {{ duration_s: 1.5 }} '
                f'gait_library_file: "{lib}"\n')
    rc, _, err = run([env.coordinator, "--config", job, "--out", env.path("on-library"),
                      "--domain", str(env.domain), "--spawn-workers", "2"], timeout=240)
    check(rc == 0, f"a job on the library file failed: {err}")
    config = env.read("on-library", "config.textproto").decode()
    check("gait_library_file" in config and "fnv1a64:" in config, config)

    # Bad input exits 2 and names it.
    bad = env.path("bad.textproto")
    for text, field in [('codesign { parameters: ["no_such"] }', "codesign.parameters[0]"),
                        ('codesign { parameters: ["pitch", "pitch"] }', "codesign.parameters[1]"),
                        ('codesign { parameters: ["pitch"] } search { initial: [0.1, 0.1, 120, 120] }',
                         "search.initial"),
                        ('gait_library_file: "/nonexistent/gaits.textproto"', "gait_library_file")]:
        with open(bad, "w") as f:
            f.write(text + "\n")
        rc, _, err = run([env.coordinator, "--config", bad, "--out", env.path("bad-run"),
                          "--local-threads", "1"])
        check(rc == 2 and field in err, f"{text}: exit {rc}, stderr: {err}")
    with open(bad, "w") as f:
        f.write("gaits { speed: -1 }\n")
    rc, _, err = run([os.path.join(bindir, "ramone-episode"), "--gait-library", bad,
                      "--gains", "hand", "--speed", "0.4"])
    check(rc == 2 and "--gait-library" in err, f"bad library: exit {rc}, stderr: {err}")
    print("bad configs and a bad library exit 2")


if __name__ == "__main__":
    main(test, sys.argv)

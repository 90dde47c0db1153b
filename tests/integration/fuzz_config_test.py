"""A bounded, seeded fuzz test of ramone-coordinator's input handling.

It mutates the shipped job configs (values out of range, NaN, inf, huge, negative, wrong types,
missing lines and sections, misspelt fields, random bytes, truncation) and command lines (bad
option values, unknown options, --out and --resume pointing at the wrong things), runs the
coordinator on each with a short time limit and asserts for every case:
  - exit 2 with an error naming a field, an option or a line of the config; or
  - a normal run: exit 0, results.json written, no evaluation came back with an error; or
  - a run still making progress at the time limit, which SIGTERM stops with exit 143 (or which
    was finishing its last stage: exit 0, "the run is complete", judged as a normal run);
never a crash, a hang, exit 1, or exit 0 with errors; and a finished run directory that cases
point --out or --resume at never changes.

The runs that go through are cheap: the shipped configs are first cut to two speeds, 16
evaluations per speed and 0.3 s episodes, and evaluated in-process. Arguments (after the
harness's): the repository's root. RAMONE_FUZZ_SEED and RAMONE_FUZZ_CASES override the seed (1)
and the number of cases (200)."""
import glob
import json
import os
import random
import re
import signal
import subprocess
import sys
import time

from harness import check, main

LIMIT_S = 6      # a case still running after this is stopped with SIGTERM
STOP_S = 40      # ... and must have exited this long after it (a loaded 2-core machine
                 # can take longer than 7 s to finish a robust generation or its validation)


def shipped_configs(root):
    paths = [os.path.join(root, "deploy", "jobs", f)
             for f in sorted(os.listdir(os.path.join(root, "deploy", "jobs")))]
    paths += [os.path.join(root, "tests", "integration", "data", "tiny-sweep.textproto"),
              os.path.join(root, "tests", "integration", "sim-short.textproto")]
    return {os.path.basename(p): open(p).read() for p in paths}


def cheap(text):
    """The same config with two speeds, 16 evaluations a speed and 0.3 s episodes."""
    text = re.sub(r"speeds: \[([^,\]]+),\s*([^,\]]+)[^\]]*\]", r"speeds: [\1, \2]", text)
    text = re.sub(r"max_evaluations: \d+", "max_evaluations: 16", text)
    return re.sub(r"duration_s: [0-9.]+", "duration_s: 0.3", text)


def field_names(root):
    names = set()
    for path in sorted(glob.glob(os.path.join(root, "proto", "*.proto"))):
        with open(path) as f:
            for line in f:
                m = re.match(r"\s*(?:optional |repeated )?[\w.]+ (\w+) = \d+;", line)
                if m:
                    names.add(m.group(1))
    return names


BAD_NUMBERS = ["nan", "-nan", "inf", "-inf", "-1", "0", "-0", "1e300", "-1e300", "1e9", "1e10",
               "2147483648", "-2147483649", "18446744073709551616", "99999999999999999999999",
               "1e-300", "0.5", "7", "3.5", "abc", '"text"', "", "1e", "0x10", "1,", "[1]",
               "OBJECTIVE_SPHERE"]
ENUMS = ["OBJECTIVE_EPISODE", "OBJECTIVE_SPHERE", "OBJECTIVE_ROSENBROCK", "OBJECTIVE_RASTRIGIN",
         "OBJECTIVE_UNSPECIFIED", "TRANSFORM_LINEAR", "TRANSFORM_LOG", "TRANSFORM_UNSPECIFIED",
         "99", "-1", "BOGUS"]


def mutate(rng, text):
    """One random change to a config's text; returns (text, what)."""
    kind = rng.choice(["number", "number", "number", "number", "enum", "drop_line",
                       "drop_section", "duplicate_line", "misspell", "bytes", "truncate",
                       "add_field"])
    lines = text.split("\n")
    if kind == "number":
        spots = [m for m in re.finditer(r"(?<=[:\[,\s])-?[0-9][0-9.e+-]*", text)]
        if spots:
            m = rng.choice(spots)
            new = rng.choice(BAD_NUMBERS + [repr(rng.uniform(-1e6, 1e6))])
            return text[:m.start()] + new + text[m.end():], f"number {m.group(0)} -> {new}"
    if kind == "enum":
        spots = list(re.finditer(r"\b(OBJECTIVE|TRANSFORM)_[A-Z]+\b", text))
        if spots:
            m = rng.choice(spots)
            new = rng.choice(ENUMS)
            return text[:m.start()] + new + text[m.end():], f"enum {m.group(0)} -> {new}"
    if kind == "drop_line":
        i = rng.randrange(len(lines))
        return "\n".join(lines[:i] + lines[i + 1:]), f"line {i + 1} dropped"
    if kind == "drop_section":
        m = list(re.finditer(r"\n(\w+) \{[^{}]*\}", text))
        if m:
            s = rng.choice(m)
            return text[:s.start()] + text[s.end():], f"section {s.group(1)} dropped"
    if kind == "duplicate_line":
        i = rng.randrange(len(lines))
        return "\n".join(lines[:i + 1] + [lines[i]] + lines[i + 1:]), f"line {i + 1} twice"
    if kind == "misspell":
        m = list(re.finditer(r"\b([a-z_]+)(?=:| \{)", text))
        if m:
            s = rng.choice(m)
            return text[:s.start()] + s.group(1) + "x" + text[s.end():], f"{s.group(1)} misspelt"
    if kind == "bytes":
        at = rng.randrange(len(text) + 1)
        junk = "".join(chr(rng.randrange(1, 256)) for _ in range(rng.randrange(1, 12)))
        return text[:at] + junk + text[at:], f"{len(junk)} random bytes at {at}"
    if kind == "truncate":
        at = rng.randrange(len(text))
        return text[:at], f"cut at {at}"
    field = rng.choice(["speeds: [0.2]", "cmaes { lambda: 100000 }", "episode { min_steps: 0 }",
                        "stop { max_generations: -1 }", "seed: -1", "evaluate_initial: 3",
                        "speed_overrides { speed: 9 }", "search { bound_penalty: nan }",
                        "job_id: \"\"", "job_id: \"a b\"", "cmaes { mu: 100 }",
                        "episode { max_pitch_rad: inf }", "stop { target_cost: nan }"])
    return text + "\n" + field + "\n", f"appended {field}"


BAD_OPTIONS = [["--local-threads", "-1"], ["--local-threads", "abc"], ["--local-threads", "1e9"],
               ["--task-timeout", "nan"], ["--task-timeout", "inf"], ["--task-timeout", "1e10"],
               ["--task-timeout", "0"], ["--task-timeout", "-5"], ["--task-timeout", "x"],
               ["--worker-wait", "nan"], ["--worker-wait", "0"], ["--domain", "300"],
               ["--domain", "-1"], ["--spawn-workers", "99"], ["--min-workers", "-1"],
               ["--tasks-per-slot", "0"], ["--bogus"], ["--local-threads"],
               ["--min-workers", "1", "--local-threads", "2"]]


def snapshot(path):
    return {f: open(os.path.join(path, f), "rb").read() for f in sorted(os.listdir(path))}


def run_case(env, args, case_dir):
    out_path = os.path.join(case_dir, "stderr.txt")
    with open(out_path, "wb") as err:
        p = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=err)
        try:
            rc = p.wait(timeout=LIMIT_S)
            stopped = False
        except subprocess.TimeoutExpired:
            stopped = True
            p.send_signal(signal.SIGTERM)
            try:
                rc = p.wait(timeout=STOP_S / 2)
            except subprocess.TimeoutExpired:
                p.send_signal(signal.SIGTERM)  # the second one ends it at once
                try:
                    rc = p.wait(timeout=STOP_S / 2)
                except subprocess.TimeoutExpired:
                    p.kill()
                    p.wait()
                    rc = "hang"
    return rc, stopped, open(out_path, errors="replace").read()


def verdict(rc, stopped, log, out_dir, names):
    """None when the outcome is allowed, else what is wrong."""
    errors = [l for l in log.splitlines() if "[error]" in l]
    if rc == "hang":
        return "did not stop on SIGTERM (twice)"
    if stopped:
        if rc == 0 and "the run is complete" in log:
            stopped = False  # the signal came as the last stage finished: judged as a run
        elif rc != 143:
            return f"exit {rc} on SIGTERM"
        elif "final counts:" not in log:
            return "stopped without its final counts"
        else:
            return None
    if rc == 2:
        # The coordinator's own refusals are spdlog error lines; the option parser's are plain.
        message = errors[-1] if errors else log.strip()
        if not message:
            return "exit 2 without a message"
        words = set(re.findall(r"[a-z_]+", message))
        named = (words & names) or re.search(r"--[a-z]", message) or \
            re.search(r"line \d+", message)
        return None if named else f"exit 2 naming no field or option: {message[-300:]}"
    if rc == 0:
        try:
            with open(os.path.join(out_dir, "results.json")) as f:
                results = json.load(f)
        except (OSError, ValueError) as e:
            return f"exit 0 without a readable results.json ({e})"
        with open(os.path.join(out_dir, "evaluations.csv")) as f:
            rows = f.read().splitlines()
        bad = [r for r in rows[1:] if not r.endswith(",")]
        if bad:
            return f"exit 0 with {len(bad)} evaluation error(s), e.g. {bad[0][-120:]}"
        if not results.get("speeds"):
            return "exit 0 with no speed in results.json"
        return None
    return f"exit {rc}: {errors[-1] if errors else log[-500:]}"


def test(env):
    root = sys.argv[6]
    seed = int(os.environ.get("RAMONE_FUZZ_SEED", "1"))
    n_cases = int(os.environ.get("RAMONE_FUZZ_CASES", "200"))
    rng = random.Random(seed)
    names = field_names(root)
    configs = {k: cheap(v) for k, v in shipped_configs(root).items()}

    # A finished run that cases aim --out and --resume at.
    existing = env.path("existing")
    base = env.path("base.textproto")
    with open(base, "w") as f:
        f.write(configs["analytic-rosenbrock.textproto"])
    p = subprocess.run([env.coordinator, "--config", base, "--out", existing, "--local-threads",
                        "1"], capture_output=True, timeout=120)
    check(p.returncode == 0, "the reference run failed:\n" + p.stderr.decode(errors="replace"))
    before = snapshot(existing)

    t0 = time.time()
    findings, outcomes = [], {}
    for case in range(n_cases):
        case_dir = env.path(f"case{case}")
        os.makedirs(case_dir)
        name = rng.choice(sorted(configs))
        text, what = configs[name], []
        for _ in range(rng.choice([0, 1, 1, 1, 2, 3])):
            text, w = mutate(rng, text)
            what.append(w)
        job = os.path.join(case_dir, "job.textproto")
        with open(job, "w", errors="surrogateescape") as f:
            f.write(text)
        out_dir = os.path.join(case_dir, "out")
        args = [env.coordinator, "--config", job, "--out", out_dir, "--local-threads",
                rng.choice(["1", "2"])]
        r = rng.random()
        if r < 0.15:
            opt = rng.choice(BAD_OPTIONS)
            args += opt
            what.append("options " + " ".join(opt))
        elif r < 0.22:
            args[args.index("--out") + 1] = existing
            out_dir = existing
            what.append("--out an existing run")
        elif r < 0.28:
            args = [env.coordinator, "--resume", existing, "--config", job, "--local-threads", "1"]
            out_dir = existing
            what.append("--resume the existing run with this config")
        elif r < 0.31:
            args[args.index("--out") + 1] = job
            what.append("--out a file")
        elif r < 0.33:
            args = [env.coordinator, "--resume", case_dir, "--local-threads", "1"]
            what.append("--resume a directory without a run")
        rc, stopped, log = run_case(env, args, case_dir)
        wrong = verdict(rc, stopped, log, out_dir, names)
        key = "stopped" if stopped else str(rc)
        outcomes[key] = outcomes.get(key, 0) + 1
        if wrong:
            findings.append(f"case {case} ({name}; {'; '.join(what) or 'unchanged'}): {wrong}")
        if snapshot(existing) != before:
            findings.append(f"case {case} ({name}; {'; '.join(what)}): the existing run changed")
            before = snapshot(existing)
    elapsed = time.time() - t0
    summary = ", ".join(f"{k}: {v}" for k, v in sorted(outcomes.items()))
    print(f"fuzz: seed {seed}, {n_cases} cases in {elapsed:.0f} s ({summary}); "
          f"{len(findings)} finding(s)")
    for f in findings:
        print("  " + f)
    check(not findings, f"{len(findings)} fuzz finding(s)")


if __name__ == "__main__":
    main(test, sys.argv)

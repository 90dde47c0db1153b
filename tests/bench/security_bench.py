#!/usr/bin/env python3
"""The throughput cost of DDS Security, in one run: the analytic 4-D Rosenbrock job
(deploy/jobs/analytic-rosenbrock.textproto, 12371 evaluations of a function that costs
microseconds, so the wire is all there is) on two analytic workers over loopback, once with
deploy/cyclonedds/loopback.xml and once with loopback.xml + secure.xml (authentication, access
control, AES-GCM encryption of discovery, liveliness and data), alternating, ROUNDS times each.

Evaluations per second are counted from the coordinator's "worker(s) live" log line to its
"results in" line, so discovery and the security handshake are left out; they are reported
separately (process start to "worker(s) live"). Prints the medians and their ratio.

    tests/bench/security_bench.py [BUILD_BIN] [--rounds N] [--tasks-per-slot K]

Domains 83 (plain) and 84 (secured); certificates from scripts/make-certs in a temporary
directory. Not a ctest test (a benchmark: numbers, no pass/fail)."""
import argparse
import datetime
import os
import re
import shutil
import statistics
import subprocess
import tempfile
import time

SOURCE = os.path.abspath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
DDS = os.path.join(SOURCE, "deploy", "cyclonedds")
JOB = os.path.join(SOURCE, "deploy", "jobs", "analytic-rosenbrock.textproto")
STAMP = re.compile(r"^\[(\d{4}-\d\d-\d\d \d\d:\d\d:\d\d\.\d{3})\]")


def stamp(line):
    m = STAMP.match(line)
    return datetime.datetime.strptime(m.group(1), "%Y-%m-%d %H:%M:%S.%f").timestamp() if m else None


def environ(secure, certs, identity):
    e = {k: v for k, v in os.environ.items() if not k.startswith(("RAMONE_", "CYCLONEDDS"))}
    e["CYCLONEDDS_URI"] = "file://" + os.path.join(DDS, "loopback.xml")
    if secure:
        e["CYCLONEDDS_URI"] += ",file://" + os.path.join(DDS, "secure.xml")
        e["RAMONE_DDS_CERTS"] = certs
        e["RAMONE_DDS_IDENTITY"] = identity
    return e


def one(bin_dir, tmp, secure, certs, rnd, tasks_per_slot):
    domain = "84" if secure else "83"
    tag = f"{'secure' if secure else 'plain'}-{rnd}"
    workers = [subprocess.Popen([os.path.join(bin_dir, "ramone-worker"), "--backend", "analytic",
                                 "--domain", domain, "--job", "analytic-rosenbrock", "--id", w],
                                env=environ(secure, certs, w), stdout=subprocess.DEVNULL,
                                stderr=subprocess.DEVNULL) for w in ("w1", "w2")]
    t0 = time.time()
    p = subprocess.run([os.path.join(bin_dir, "ramone-coordinator"), "--config", JOB, "--out",
                        os.path.join(tmp, tag), "--domain", domain, "--min-workers", "2",
                        "--tasks-per-slot", str(tasks_per_slot)],
                       env=environ(secure, certs, "coordinator"), capture_output=True, text=True)
    for w in workers:
        w.terminate()
        w.wait()
    if p.returncode != 0:
        raise SystemExit(f"{tag}: coordinator failed:\n{p.stderr[-3000:]}")
    lines = p.stderr.splitlines()
    live = next(stamp(l) for l in lines if "worker(s) live" in l)
    done = next(stamp(l) for l in lines if "results in" in l)
    with open(os.path.join(tmp, tag, "evaluations.csv")) as f:
        evals = sum(1 for _ in f) - 1
    return evals / (done - live), live - t0, evals


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("bin", nargs="?", default=os.path.join(SOURCE, "build", "bin"))
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--tasks-per-slot", type=int, default=2)
    a = ap.parse_args()
    tmp = tempfile.mkdtemp(prefix="ramone-secbench-")
    try:
        certs = os.path.join(tmp, "certs")
        subprocess.run([os.path.join(SOURCE, "scripts", "make-certs"), certs, "w1", "w2"],
                       check=True, stdout=subprocess.DEVNULL)
        rate = {False: [], True: []}
        startup = {False: [], True: []}
        for r in range(a.rounds):
            for secure in (False, True):
                eps, st, n = one(a.bin, tmp, secure, certs, r, a.tasks_per_slot)
                rate[secure].append(eps)
                startup[secure].append(st)
                print(f"round {r} {'secure' if secure else 'plain '}: {n} evaluations, "
                      f"{eps:8.0f} evaluations/s, {st:.2f} s to all workers live", flush=True)
        mp, ms = statistics.median(rate[False]), statistics.median(rate[True])
        print(f"median plain  {mp:8.0f} evaluations/s, startup {statistics.median(startup[False]):.2f} s")
        print(f"median secure {ms:8.0f} evaluations/s, startup {statistics.median(startup[True]):.2f} s")
        print(f"secure / plain: {ms / mp:.2f} (tasks per slot {a.tasks_per_slot}, "
              f"{a.rounds} rounds each, 2 analytic workers, loopback, {os.cpu_count()} cores)")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()

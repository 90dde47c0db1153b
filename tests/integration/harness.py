"""Helpers for the integration tests: real ramone-coordinator and ramone-worker
processes over loopback DDS (CYCLONEDDS_URI is set by ctest), one domain id per
test, every run in a temporary directory."""

import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time


class Env:
    def __init__(self, argv):
        # argv: coordinator worker intruder job domain
        self.coordinator, self.worker, self.intruder, self.job, domain = argv[1:6]
        self.domain = int(domain)
        self.tmp = tempfile.mkdtemp(prefix="ramone-it-")
        self.children = []
        assert os.environ.get("CYCLONEDDS_URI"), "CYCLONEDDS_URI must be set (ctest does)"

    def path(self, *parts):
        return os.path.join(self.tmp, *parts)

    def start(self, args, log):
        f = open(self.path(log), "wb")
        p = subprocess.Popen(args, stdout=f, stderr=subprocess.STDOUT)
        self.children.append(p)
        return p

    def coordinator_args(self, out, *extra):
        return [self.coordinator, "--config", self.job, "--out", self.path(out),
                "--domain", str(self.domain), "--task-timeout", "5", *extra]

    def run_coordinator(self, out, *extra, timeout=120):
        p = self.start(self.coordinator_args(out, *extra), out + ".log")
        rc = p.wait(timeout=timeout)
        check(rc == 0, f"coordinator for {out} exited with {rc}; log:\n{self.log(out + '.log')}")
        return self.log(out + ".log")

    def start_worker(self, wid, job_id, *extra, backend="analytic"):
        return self.start([self.worker, "--backend", backend, "--domain", str(self.domain),
                           "--job", job_id, "--id", wid, *extra], f"worker-{wid}.log")

    def reference(self):
        """The same job evaluated in-process, one thread: what every DDS run must reproduce."""
        p = self.start([self.coordinator, "--config", self.job, "--out", self.path("ref"),
                        "--local-threads", "1"], "ref.log")
        check(p.wait(timeout=120) == 0, "reference run failed:\n" + self.log("ref.log"))
        return self.read("ref", "results.json"), self.read("ref", "evaluations.csv")

    def disturbed_run(self, out, ref, job_id, workers, disturbed, rows, sig, backend="analytic",
                      timeout=120):
        """`workers` workers and a coordinator that waits for all of them; once `rows`
        evaluations are in, `sig` (SIGKILL, SIGSTOP) goes to the first `disturbed` workers. The
        run must end with the reference's files (ref: results.json and evaluations.csv bytes) and
        with the disturbed workers noticed. Every worker is stopped afterwards; returns the
        coordinator's final counts."""
        ws = [self.start_worker(f"{out}{i}", job_id, backend=backend) for i in range(workers)]
        log = out + ".log"
        coord = self.start(self.coordinator_args(out, "--min-workers", str(workers)), log)
        self.wait_rows(out, rows)
        for w in ws[:disturbed]:
            os.kill(w.pid, sig)
        what = f"{sig.name} to {disturbed} of {workers} workers"
        check(coord.wait(timeout=timeout) == 0, f"coordinator failed ({what}):\n" + self.log(log))
        counts = final_counts(self.log(log))
        check(counts["workers lost"] >= disturbed, f"{what}: not noticed: {counts}")
        ref_json, ref_csv = ref
        check(self.read(out, "results.json") == ref_json, f"results.json differs after {what}")
        check(self.read(out, "evaluations.csv") == ref_csv, f"evaluations.csv differs after {what}")
        for w in ws:
            if w.poll() is None:
                os.kill(w.pid, signal.SIGCONT)
                w.terminate()
                w.wait(timeout=10)
        return counts

    def read(self, *parts):
        with open(self.path(*parts), "rb") as f:
            return f.read()

    def log(self, name):
        with open(self.path(name), "r", errors="replace") as f:
            return f.read()

    def csv_rows(self, out):
        try:
            with open(self.path(out, "evaluations.csv"), "rb") as f:
                return max(0, f.read().count(b"\n") - 1)
        except FileNotFoundError:
            return 0

    def wait_rows(self, out, n, timeout=60):
        until = time.time() + timeout
        while self.csv_rows(out) < n:
            check(time.time() < until, f"{out}: fewer than {n} evaluations after {timeout} s")
            time.sleep(0.005)

    def cleanup(self):
        for p in self.children:
            if p.poll() is None:
                try:
                    os.kill(p.pid, signal.SIGCONT)
                except ProcessLookupError:
                    pass
                p.kill()
                p.wait()


def final_counts(log):
    """The coordinator's last 'dds: final counts' line as a dict of name -> int."""
    lines = [l for l in log.splitlines() if "dds: final counts:" in l]
    check(lines, "no 'dds: final counts' line in the coordinator log")
    counts = {}
    for name, value in re.findall(r"([a-z ]+?) (\d+)(?:,|$)", lines[-1].split("final counts:")[1]):
        counts[name.strip()] = int(value)
    return counts


def check(cond, message):
    if not cond:
        raise AssertionError(message)


def main(test, argv):
    env = Env(argv)
    try:
        t0 = time.time()
        test(env)
        print(f"PASS in {time.time() - t0:.1f} s")
        shutil.rmtree(env.tmp, ignore_errors=True)
    except Exception:
        print(f"FAIL (files in {env.tmp})", file=sys.stderr)
        raise
    finally:
        env.cleanup()

#!/usr/bin/env python3
"""What a flood of fresh worker ids costs the coordinator, in one run: the analytic 4-D
Rosenbrock job (deploy/jobs/analytic-rosenbrock.textproto) on WORKERS analytic workers over
loopback, undisturbed and under a flood of statuses under never-seen worker ids (dds_intruder
--fresh-ids: IDS ids every TICK_MS milliseconds from one writer, 16,000 per 250 ms by default).

Each run starts a coordinator, then its workers, and times the job from the workers' start to
the coordinator's exit (the workers' join included: under a flood they must still get in).
  undisturbed: ROUNDS runs, workers started 1 s after the coordinator.
  flooded:     the flood starts first; in the first run the coordinator waits for workers
               under the flood for HOLD seconds before they start (so that one coordinator is
               flooded for HOLD seconds plus its job, the RSS series below), then ROUNDS - 1
               runs as undisturbed ones, the flood still going.
The coordinator's RSS (VmRSS) is sampled every 0.25 s; its CPU time (user + system) is read
at its last sample. Prints the RSS series of the long flooded run, the job's median wall time
and CPU time undisturbed and flooded and their ratio, and whether every run's results.json and
evaluations.csv equal the first undisturbed run's.

    tests/bench/flood_bench.py [--bin BUILD_BIN] [--intruder PATH] [--workers 2] [--rounds 3]
                               [--hold 55] [--ids 16000] [--tick-ms 250] [--domain 62]

--bin holds ramone-coordinator and ramone-worker (measure another build's coordinator by
pointing --bin at it; --intruder defaults to BUILD_BIN/dds_intruder). Domain 62 by default.
Not a ctest test (a benchmark: numbers, no pass/fail)."""
import argparse
import json
import os
import signal
import statistics
import subprocess
import sys
import tempfile
import threading
import time

SOURCE = os.path.abspath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
JOB = os.path.join(SOURCE, "deploy", "jobs", "analytic-rosenbrock.textproto")
JOB_ID = "analytic-rosenbrock"
TICK = os.sysconf("SC_CLK_TCK")


def rss_mb(pid):
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1]) / 1024
    except (FileNotFoundError, ProcessLookupError):
        pass
    return None


def cpu_s(pid):
    try:
        with open(f"/proc/{pid}/stat") as f:
            fields = f.read().rsplit(")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / TICK  # utime, stime
    except (FileNotFoundError, ProcessLookupError, IndexError):
        return None


class Sampler(threading.Thread):
    """(seconds since start, RSS MB) every 0.25 s and the last CPU time, until the process ends."""

    def __init__(self, proc):
        super().__init__(daemon=True)
        self.proc, self.t0, self.series, self.cpu = proc, time.time(), [], 0.0
        self.start()

    def run(self):
        while self.proc.poll() is None:
            r, c = rss_mb(self.proc.pid), cpu_s(self.proc.pid)
            if r is not None:
                self.series.append((time.time() - self.t0, r))
            if c is not None:
                self.cpu = c
            time.sleep(0.25)


def read(path):
    with open(path, "rb") as f:
        return f.read()


def run_job(args, tmp, tag, env, hold):
    """One coordinator and its workers; returns (wall s from the workers' start, sampler, files)."""
    out = os.path.join(tmp, tag)
    log = open(os.path.join(tmp, tag + ".log"), "wb")
    coord = subprocess.Popen([os.path.join(args.bin, "ramone-coordinator"), "--config", JOB,
                              "--out", out, "--domain", str(args.domain), "--min-workers",
                              str(args.workers), "--worker-wait", str(hold + 120)],
                             env=env, stdout=log, stderr=subprocess.STDOUT)
    sampler = Sampler(coord)
    time.sleep(hold)
    t0 = time.time()
    workers = [subprocess.Popen([os.path.join(args.bin, "ramone-worker"), "--backend", "analytic",
                                 "--domain", str(args.domain), "--job", JOB_ID,
                                 "--id", f"{tag}-w{i}"], env=env, stdout=subprocess.DEVNULL,
                                stderr=subprocess.DEVNULL) for i in range(args.workers)]
    rc = coord.wait(timeout=hold + 600)
    wall = time.time() - t0
    sampler.join()
    for w in workers:
        w.terminate()
    for w in workers:
        w.wait(timeout=30)
    if rc != 0:
        sys.exit(f"{tag}: coordinator exited {rc}; see {log.name}")
    return wall, sampler, (read(os.path.join(out, "results.json")),
                           read(os.path.join(out, "evaluations.csv")))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--bin", default=os.path.join(SOURCE, "build", "bin"))
    ap.add_argument("--intruder")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--hold", type=float, default=55)
    ap.add_argument("--ids", type=int, default=16000)
    ap.add_argument("--tick-ms", type=int, default=250)
    ap.add_argument("--domain", type=int, default=62)
    ap.add_argument("--json", help="also write the figures here")
    args = ap.parse_args()
    intruder = args.intruder or os.path.join(args.bin, "dds_intruder")
    env = {k: v for k, v in os.environ.items() if not k.startswith("CYCLONEDDS")}
    env["CYCLONEDDS_URI"] = "file://" + os.path.join(SOURCE, "deploy", "cyclonedds",
                                                      "loopback.xml")
    tmp = tempfile.mkdtemp(prefix="ramone-flood-")
    print(f"coordinator {args.bin}/ramone-coordinator, {args.workers} workers, flood of "
          f"{args.ids} fresh ids per {args.tick_ms} ms; runs under {tmp}")

    calm = [run_job(args, tmp, f"calm{i}", env, 1.0) for i in range(args.rounds)]
    reference = calm[0][2]

    flood_log = open(os.path.join(tmp, "intruder.log"), "wb")
    flood = subprocess.Popen([intruder, "--domain", str(args.domain), "--job", JOB_ID,
                              "--seconds", "100000", "--fresh-ids", str(args.ids), "--tick-ms",
                              str(args.tick_ms)], env=env, stdout=flood_log,
                             stderr=subprocess.STDOUT)
    t_flood = time.time()
    flooded = [run_job(args, tmp, "flood0", env, args.hold)]
    flooded += [run_job(args, tmp, f"flood{i}", env, 1.0) for i in range(1, args.rounds)]
    flood_s = time.time() - t_flood
    flood.send_signal(signal.SIGINT)
    try:
        flood.wait(timeout=10)
    except subprocess.TimeoutExpired:
        flood.kill()
        flood.wait()

    series = flooded[0][1].series
    print(f"\ncoordinator RSS under the flood (first flooded run, workers started at "
          f"{args.hold:.0f} s):")
    print("  t [s]   RSS [MB]")
    next_t = 0.0
    for t, r in series:
        if t >= next_t:
            print(f"  {t:5.1f}   {r:7.1f}")
            next_t += 5
    if series:
        print(f"  {series[-1][0]:5.1f}   {series[-1][1]:7.1f}  (last sample)")
    peak = lambda runs: max(r for _, s, _ in runs for _, r in s.series)
    walls0 = [w for w, _, _ in calm]
    walls1 = [w for w, _, _ in flooded]
    wall0 = statistics.median(walls0)
    same = all(files == reference for _, _, files in calm + flooded)
    fmt = lambda xs: ", ".join(f"{x:.2f}" for x in xs)
    print(f"\njob wall time from the workers' start [s]: undisturbed {fmt(walls0)} (median "
          f"{wall0:.2f}); flooded {fmt(walls1)} (the first after {args.hold:.0f} s of flood)")
    print(f"ratio to the undisturbed median: first flooded run {walls1[0] / wall0:.2f}, median "
          f"of the flooded runs {statistics.median(walls1) / wall0:.2f}")
    print(f"coordinator CPU per run [s]: undisturbed {fmt(s.cpu for _, s, _ in calm)}; flooded "
          f"{fmt(s.cpu for _, s, _ in flooded)} (the first over "
          f"{series[-1][0] if series else 0:.0f} s)")
    print(f"peak RSS: undisturbed {peak(calm):.1f} MB, flooded {peak(flooded):.1f} MB")
    print(f"files identical to the first undisturbed run's: {same}")
    print(f"flood: {flood_s:.0f} s; {open(flood_log.name).read().strip().splitlines()[-1:]}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"wall_undisturbed": [w for w, _, _ in calm],
                       "wall_flooded": [w for w, _, _ in flooded],
                       "cpu_undisturbed": [s.cpu for _, s, _ in calm],
                       "cpu_flooded": [s.cpu for _, s, _ in flooded],
                       "rss_series": series, "identical": same}, f)
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/env python3
"""The service at a cluster's size, on one machine: HOSTS worker hosts in network namespaces
(each a veth pair to a bridge in a switch namespace, addresses 10.78.0.x/24, the netns test's
machinery), PER_HOST single-slot workers on each, and the coordinator on a host of its own, all
with deploy/cyclonedds/cluster.xml (RAMONE_DDS_INTERFACE=eth0, the workers' peer the
coordinator's address). For the analytic Rosenbrock job (deploy/jobs/analytic-rosenbrock
.textproto, analytic workers) and then a short robust episode job
(tests/integration/robust-short.textproto, sim workers) it reports
  join     seconds from the workers' start until the coordinator logs all of them live;
  cpu/eval the coordinator's CPU time (user + system) per evaluation, join included;
  rss      the coordinator's peak RSS;
  traffic  bytes per second through the coordinator's interface (both ways) while the workers
           join, and while the job runs (discovery, heartbeats, tasks and results);
  files    whether results.json and evaluations.csv equal an in-process run's (--local-threads 1).

    sudo tests/bench/cluster_bench.py [--bin BUILD_BIN] [--hosts 16] [--per-host 16]
                                      [--jobs analytic,robust] [--domain 64] [--idle]
--idle first measures 10 s of traffic with every (analytic) worker joined and no job running
(discovery, liveliness and the workers' heartbeats).

Needs root (ip netns). Nothing leaves the namespaces (no route but 10.78.0.0/24); every
namespace and process is removed at the end. Not a ctest test (a benchmark, run by hand)."""
import argparse
import os
import re
import signal
import subprocess
import sys
import tempfile
import threading
import time

SOURCE = os.path.abspath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
sys.path.insert(0, os.path.join(SOURCE, "tests", "integration"))
from cluster_util import TestNetwork  # noqa: E402  (the netns test's hosts)

CLUSTER_XML = os.path.join(SOURCE, "deploy", "cyclonedds", "cluster.xml")
JOBS = {"analytic": (os.path.join(SOURCE, "deploy", "jobs", "analytic-rosenbrock.textproto"),
                     "analytic-rosenbrock", "analytic"),
        "robust": (os.path.join(SOURCE, "tests", "integration", "robust-short.textproto"),
                   "robust-short", "sim")}
PREFIX = "ramone-cb-"
SUBNET = "10.78.0"
TICK = os.sysconf("SC_CLK_TCK")


def environ(net, host):
    e = {k: v for k, v in os.environ.items() if not k.startswith(("CYCLONEDDS", "RAMONE_DDS"))}
    e["CYCLONEDDS_URI"] = "file://" + CLUSTER_XML
    e["RAMONE_DDS_INTERFACE"] = "eth0"
    if host != "c":
        e["RAMONE_DDS_PEER"] = net.addr("c")
    return e


def proc_stat(pid):
    try:
        with open(f"/proc/{pid}/stat") as f:
            fields = f.read().rsplit(")", 1)[1].split()
        with open(f"/proc/{pid}/status") as f:
            rss = next(int(l.split()[1]) for l in f if l.startswith("VmRSS:")) / 1024
        return (int(fields[11]) + int(fields[12])) / TICK, rss
    except (FileNotFoundError, ProcessLookupError, StopIteration, IndexError):
        return None


def read(path):
    with open(path, "rb") as f:
        return f.read()


def one_job(args, net, tmp, name, procs):
    config, job_id, backend = JOBS[name]
    n = args.hosts * args.per_host
    ref = os.path.join(tmp, f"{name}-ref")
    subprocess.run([os.path.join(args.bin, "ramone-coordinator"), "--config", config, "--out", ref,
                    "--local-threads", "1"], check=True, stdout=subprocess.DEVNULL,
                   stderr=subprocess.DEVNULL)
    out = os.path.join(tmp, name)
    log_path = os.path.join(tmp, f"{name}.log")
    coord = subprocess.Popen([*net.exec_prefix("c"), os.path.join(args.bin, "ramone-coordinator"),
                              "--config", config, "--out", out, "--domain", str(args.domain),
                              "--min-workers", str(n), "--worker-wait", "600",
                              "--task-timeout", "120"],
                             env=environ(net, "c"), stdout=open(log_path, "wb"),
                             stderr=subprocess.STDOUT)
    procs.append(coord)
    time.sleep(1)
    # The coordinator's own process (ip netns exec execs it, so the pid is the same).
    peak, cpu = [0.0], [0.0]

    def sample():
        while coord.poll() is None:
            s = proc_stat(coord.pid)
            if s:
                cpu[0], peak[0] = s[0], max(peak[0], s[1])
            time.sleep(0.25)

    sampler = threading.Thread(target=sample, daemon=True)
    sampler.start()
    b0, t0 = net.bytes("c"), time.time()
    workers = []
    for h in net.hosts[1:]:
        for j in range(args.per_host):
            wid = f"{h}-w{j}"
            workers.append(subprocess.Popen(
                [*net.exec_prefix(h), os.path.join(args.bin, "ramone-worker"), "--backend",
                 backend, "--domain", str(args.domain), "--job", job_id, "--id", wid],
                env=environ(net, h), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
    procs.extend(workers)
    joined = None
    while coord.poll() is None and joined is None:
        with open(log_path, errors="replace") as f:
            if re.search(r"dds: \d+ worker\(s\) live", f.read()):
                joined = time.time() - t0
        time.sleep(0.2)
    b1, t1 = net.bytes("c"), time.time()
    rc = coord.wait(timeout=3600)
    b2, t2 = net.bytes("c"), time.time()
    sampler.join()
    for w in workers:
        w.terminate()
    for w in workers:
        try:
            w.wait(timeout=30)
        except subprocess.TimeoutExpired:
            w.kill()
    if rc != 0:
        sys.exit(f"{name}: coordinator exited {rc}; see {log_path}")
    evals = sum(1 for _ in open(os.path.join(out, "evaluations.csv"))) - 1
    same = all(read(os.path.join(out, f)) == read(os.path.join(ref, f))
               for f in ("results.json", "evaluations.csv"))
    return {"job": name, "workers": n, "join_s": joined, "evals": evals,
            "cpu_s": cpu[0], "cpu_per_eval_us": 1e6 * cpu[0] / max(evals, 1), "rss_mb": peak[0],
            "join_kBps": (b1 - b0) / max(t1 - t0, 1e-9) / 1e3,
            "job_kBps": (b2 - b1) / max(t2 - t1, 1e-9) / 1e3, "job_s": t2 - t1,
            "identical": same}


def idle_traffic(args, net, tmp, procs, window=10.0):
    """Bytes per second through the coordinator's interface with every analytic worker joined and
    no job running (the coordinator waits for one worker more): discovery, liveliness and the
    workers' heartbeats (one status per worker every 250 ms). Returns (kB/s, status kB/s)."""
    config, job_id, backend = JOBS["analytic"]
    n = args.hosts * args.per_host
    log_path = os.path.join(tmp, "idle.log")
    coord = subprocess.Popen([*net.exec_prefix("c"), os.path.join(args.bin, "ramone-coordinator"),
                              "--config", config, "--out", os.path.join(tmp, "idle"), "--domain",
                              str(args.domain), "--min-workers", str(n + 1), "--worker-wait",
                              "600"], env=environ(net, "c"), stdout=open(log_path, "wb"),
                             stderr=subprocess.STDOUT)
    procs.append(coord)
    workers = [subprocess.Popen([*net.exec_prefix(h), os.path.join(args.bin, "ramone-worker"),
                                 "--backend", backend, "--domain", str(args.domain), "--job",
                                 job_id, "--id", f"{h}-w{j}"], env=environ(net, h),
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
               for h in net.hosts[1:] for j in range(args.per_host)]
    procs.extend(workers)
    while coord.poll() is None:
        with open(log_path, errors="replace") as f:
            if f"{n} of {n + 1} live" in f.read():
                break
        time.sleep(0.5)
    time.sleep(2)
    b0, t0 = net.bytes("c"), time.time()
    time.sleep(window)
    rate = (net.bytes("c") - b0) / (time.time() - t0) / 1e3
    for p in [coord] + workers:
        p.terminate()
    for p in [coord] + workers:
        p.wait(timeout=30)
    return rate


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--bin", default=os.path.join(SOURCE, "build", "bin"))
    ap.add_argument("--hosts", type=int, default=16)
    ap.add_argument("--per-host", type=int, default=16)
    ap.add_argument("--jobs", default="analytic,robust")
    ap.add_argument("--domain", type=int, default=64)
    ap.add_argument("--idle", action="store_true",
                    help="first, the traffic with every worker joined and no job running")
    args = ap.parse_args()
    if os.geteuid() != 0:
        sys.exit("cluster_bench: needs root (network namespaces)")
    if args.per_host > 30:
        sys.exit("cluster_bench: --per-host at most 30 (cluster.xml's MaxAutoParticipantIndex 32)")
    tmp = tempfile.mkdtemp(prefix="ramone-cluster-")
    net = TestNetwork(PREFIX, SUBNET, ["c"] + [f"h{i}" for i in range(args.hosts)])
    procs = []
    signal.signal(signal.SIGTERM, lambda *_: sys.exit("cluster_bench: terminated"))
    rows = []
    try:
        net.up()
        if args.idle:
            n = args.hosts * args.per_host
            print(f"idle     {n:4d} workers joined, no job: {idle_traffic(args, net, tmp, procs):.0f} "
                  f"kB/s through the coordinator's interface", flush=True)
        for name in filter(None, args.jobs.split(",")):
            rows.append(one_job(args, net, tmp, name, procs))
            r = rows[-1]
            print(f"{r['job']:8s} {r['workers']:4d} workers: join {r['join_s']:.1f} s, "
                  f"{r['evals']} evaluations in {r['job_s']:.1f} s, coordinator CPU "
                  f"{r['cpu_s']:.1f} s = {r['cpu_per_eval_us']:.0f} us/evaluation, peak RSS "
                  f"{r['rss_mb']:.0f} MB, traffic {r['join_kBps']:.0f} kB/s joining, "
                  f"{r['job_kBps']:.0f} kB/s during the job, identical files: {r['identical']}",
                  flush=True)
    finally:
        for p in procs:
            if p.poll() is None:
                p.kill()
                p.wait()
        net.down()
    print(f"runs under {tmp}")
    return 0 if all(r["identical"] for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())

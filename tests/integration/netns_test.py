"""Multi-host over real network links: three test hosts in network namespaces of this test
(ip netns), each with a veth pair to a bridge in a fourth namespace (the switch), addresses
10.77.0.1-3/24 of their own. The coordinator runs on host c and a worker on each of w1 and w2,
all with deploy/cyclonedds/cluster.xml (RAMONE_DDS_INTERFACE=eth0, the workers' peer the
coordinator's address): a job completes with the results of the in-process run; then, mid-run,
w2's switch port goes down (link down) and the run still completes with the same results; then,
the link up again, the same with DDS Security (secure.xml, certificates from make-certs).

Nothing leaves the namespaces: the hosts have no route anywhere but 10.77.0.0/24, and the host
machine's own network namespace is never touched. Everything created (processes, namespaces
and the veth pairs and bridge in them) is removed at the end, also on failure or SIGTERM;
namespaces left by an earlier run that was SIGKILLed are removed at the start. Needs root
(exit 77: skipped, saying why, otherwise)."""
import os
import shutil
import signal
import subprocess
import sys

from cluster_util import (CLUSTER_XML, SECURE_XML, TestNetwork, ip, make_certs, start,
                          start_worker, stop)
from harness import check, final_counts, main

JOB_ID = "analytic-rosenbrock"
PREFIX = "ramone-nt-"
SUBNET = "10.77.0"
HOSTS = ["c", "w1", "w2"]  # 10.77.0.1-3


def host_environ(host, net, certs=None, identity=None):
    e = dict(os.environ)
    e["CYCLONEDDS_URI"] = "file://" + CLUSTER_XML
    e["RAMONE_DDS_INTERFACE"] = "eth0"
    if host != "c":
        e["RAMONE_DDS_PEER"] = net.addr("c")
    else:
        e.pop("RAMONE_DDS_PEER", None)
    for k in ("RAMONE_DDS_CERTS", "RAMONE_DDS_IDENTITY", "RAMONE_DDS_MULTICAST"):
        e.pop(k, None)
    if certs:
        e["CYCLONEDDS_URI"] += ",file://" + SECURE_XML
        e["RAMONE_DDS_CERTS"] = certs
        e["RAMONE_DDS_IDENTITY"] = identity
    return e


def run(env, net, out, cut=False, certs=None):
    workers = {h: start_worker(env, f"{h}-{out}", JOB_ID,
                               host_environ(h, net, certs, f"{h}-{out}"),
                               prefix=net.exec_prefix(h)) for h in ("w1", "w2")}
    coord = start(env, [*net.exec_prefix("c"), *env.coordinator_args(out, "--min-workers", "2")],
                  out + ".log", host_environ("c", net, certs, "coordinator"))
    if cut:
        env.wait_rows(out, 1500)
        net.set_link("w2", up=False)
        print(f"{out}: w2's link down after {env.csv_rows(out)} evaluations")
    check(coord.wait(timeout=180) == 0, f"coordinator failed:\n{env.log(out + '.log')}")
    log = env.log(out + ".log")
    for w in workers.values():
        stop(w)
    for h in ("w1", "w2"):
        check(f"worker {h}-{out} joined" in log, f"{h} did not join over the bridge:\n{log}")
    return log


def test(env):
    ref_json, ref_csv = env.reference()
    net = env.network
    net.up()
    log = run(env, net, "hosts")
    check(env.read("hosts", "results.json") == ref_json, "results.json differs across hosts")
    check(env.read("hosts", "evaluations.csv") == ref_csv, "evaluations.csv differs across hosts")
    counts = final_counts(log)
    check(counts["workers lost"] == 0, f"a worker was lost without a fault: {counts}")
    print(f"three hosts: identical; {counts}")

    log = run(env, net, "cut", cut=True)
    counts = final_counts(log)
    check(env.read("cut", "results.json") == ref_json, "results.json differs after the cut")
    check(env.read("cut", "evaluations.csv") == ref_csv, "evaluations.csv differs after the cut")
    check(counts["workers lost"] >= 1, f"the cut-off worker was not noticed: {counts}")
    check("worker w2-cut lost" in log, "w2 was not the worker lost")
    print(f"w2 cut off mid-run: identical; {counts}")

    # The same hosts with DDS Security (cluster.xml + secure.xml), w2's link up again.
    net.set_link("w2", up=True)
    certs = make_certs(env, "certs", "w1-secure", "w2-secure")
    log = run(env, net, "secure", certs=certs)
    check("secure.xml" in log, "the coordinator ran without secure.xml")
    check(env.read("secure", "results.json") == ref_json, "results.json differs, secured hosts")
    check(env.read("secure", "evaluations.csv") == ref_csv, "evaluations.csv differs, secured")
    print(f"three hosts with DDS Security: identical; {final_counts(log)}")


def skip_reason():
    if os.geteuid() != 0:
        return "needs root (network namespaces); CI runs as root"
    if shutil.which("ip") is None:
        return "needs ip (iproute2)"
    p = subprocess.run(["ip", "netns", "add", f"{PREFIX}{os.getpid()}-probe"], capture_output=True,
                       text=True)
    if p.returncode != 0:
        return f"cannot create a network namespace here: {p.stderr.strip()}"
    ip("netns", "del", f"{PREFIX}{os.getpid()}-probe", check_rc=False)
    return None


def with_network(env):
    # SIGTERM (ctest's timeout, a user) unwinds through main()'s cleanup like a failure.
    signal.signal(signal.SIGTERM, lambda *_: sys.exit("netns_test: terminated"))
    env.network = TestNetwork(PREFIX, SUBNET, HOSTS)
    env.network.remove_stale()
    try:
        test(env)
    finally:
        env.cleanup()  # processes first: they live in the namespaces
        env.network.down()
        left = env.network.left_behind()
        check(not left, f"namespaces left behind: {left}")


if __name__ == "__main__":
    reason = skip_reason()
    if reason:
        print(f"SKIP: {reason}")
        sys.exit(77)
    main(with_network, sys.argv)

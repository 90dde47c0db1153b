"""Helpers for the deployment tests (DDS Security, network namespaces, Slurm): paths of the
source tree and the binaries, per-process DDS environments, certificates."""

import os
import subprocess

from harness import check

SOURCE = os.path.abspath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
DEPLOY_DDS = os.path.join(SOURCE, "deploy", "cyclonedds")
LOOPBACK_URI = "file://" + os.path.join(DEPLOY_DDS, "loopback.xml")
SECURE_XML = os.path.join(DEPLOY_DDS, "secure.xml")
CLUSTER_XML = os.path.join(DEPLOY_DDS, "cluster.xml")


def probe_binary(env):
    return os.path.join(os.path.dirname(env.intruder), "dds_probe")


def make_certs(env, name, *worker_ids, ca_name=None):
    """scripts/make-certs into <tmp>/<name>; returns the directory."""
    out = env.path(name)
    args = [os.path.join(SOURCE, "scripts", "make-certs"), out, *worker_ids]
    if ca_name:
        args += ["--ca-name", ca_name]
    p = subprocess.run(args, capture_output=True, text=True)
    check(p.returncode == 0, f"make-certs failed: {p.stdout}{p.stderr}")
    return out


def secure_environ(certs, identity, base_uri=LOOPBACK_URI):
    """The environment of a process with DDS Security: base config plus secure.xml."""
    e = dict(os.environ)
    e["CYCLONEDDS_URI"] = f"{base_uri},file://{SECURE_XML}"
    e["RAMONE_DDS_CERTS"] = certs
    e["RAMONE_DDS_IDENTITY"] = identity
    return e


def plain_environ(uri=LOOPBACK_URI):
    e = dict(os.environ)
    e["CYCLONEDDS_URI"] = uri
    for k in ("RAMONE_DDS_CERTS", "RAMONE_DDS_IDENTITY"):
        e.pop(k, None)
    return e


def start(env, args, log, environ, stdin=None, stdout=None):
    """Like Env.start, with an environment of its own (and optional pipes)."""
    f = open(env.path(log), "wb")
    p = subprocess.Popen(args, stdin=stdin, stdout=stdout if stdout is not None else f,
                         stderr=f if stdout is not None else subprocess.STDOUT, env=environ)
    env.children.append(p)
    return p


def start_worker(env, wid, job_id, environ, backend="analytic", prefix=()):
    return start(env, [*prefix, env.worker, "--backend", backend, "--domain", str(env.domain),
                       "--job", job_id, "--id", wid], f"worker-{wid}.log", environ)


def stop(p, timeout=10):
    if p.poll() is None:
        p.terminate()
    return p.wait(timeout=timeout)


def ip(*args, check_rc=True):
    """Runs `ip ARGS`; raises AssertionError with ip's message when it fails and check_rc."""
    p = subprocess.run(["ip", *args], capture_output=True, text=True)
    check(not check_rc or p.returncode == 0, f"ip {' '.join(args)}: {p.stderr.strip()}")
    return p.stdout


class TestNetwork:
    """Test hosts in network namespaces of this process: a switch namespace with a bridge, and
    one namespace per host with a veth pair to it (eth0 in the host, a bridge port in the
    switch), the k-th host at SUBNET.(k+1)/24. The hosts have no route but their /24, and the
    machine's own namespace is never touched. Names are PREFIX<pid>-<host>, so remove_stale()
    can remove what a SIGKILLed run left."""

    def __init__(self, prefix, subnet, hosts):
        self.prefix, self.subnet, self.hosts = prefix, subnet, list(hosts)
        self.tag = f"{prefix}{os.getpid()}"
        self.created = []

    def ns(self, host):
        return f"{self.tag}-{host}"

    def addr(self, host):
        return f"{self.subnet}.{self.hosts.index(host) + 1}"

    def port(self, host):
        """The host's bridge port in the switch namespace (at most 15 characters)."""
        return f"vp{os.getpid() % 10000}p{self.hosts.index(host)}"

    def remove_stale(self):
        """Namespaces of earlier runs with this prefix whose process is gone."""
        for line in ip("netns", "list").splitlines():
            name = line.split()[0] if line.strip() else ""
            if not name.startswith(self.prefix):
                continue
            pid = name[len(self.prefix):].split("-")[0]
            if pid.isdigit() and not os.path.exists(f"/proc/{pid}"):
                ip("netns", "del", name, check_rc=False)

    def up(self):
        sw = self.ns("sw")
        ip("netns", "add", sw)
        self.created.append(sw)
        ip("-n", sw, "link", "add", "br0", "type", "bridge")
        ip("-n", sw, "link", "set", "br0", "up")
        for host in self.hosts:
            ns = self.ns(host)
            ip("netns", "add", ns)
            self.created.append(ns)
            ip("-n", ns, "link", "set", "lo", "up")
            ip("-n", sw, "link", "add", self.port(host), "type", "veth", "peer", "name", "eth0",
               "netns", ns)
            ip("-n", sw, "link", "set", self.port(host), "master", "br0", "up")
            ip("-n", ns, "addr", "add", f"{self.addr(host)}/24", "dev", "eth0")
            ip("-n", ns, "link", "set", "eth0", "up")
        # The bridge has STP off (ip's default), so its ports forward at once; DDS discovery
        # repeats its announcements anyway.

    def set_link(self, host, up):
        """The host's switch port up or down (the host's cable pulled)."""
        ip("-n", self.ns("sw"), "link", "set", self.port(host), "up" if up else "down")

    def down(self):
        for ns in reversed(self.created):
            ip("netns", "del", ns, check_rc=False)
        self.created = []

    def left_behind(self):
        """This process's namespaces that still exist."""
        return [l for l in ip("netns", "list").splitlines() if f"{self.tag}-" in l]

    def bytes(self, host):
        """Bytes received plus sent on the host's eth0."""
        out = subprocess.run([*self.exec_prefix(host), "cat",
                              "/sys/class/net/eth0/statistics/rx_bytes",
                              "/sys/class/net/eth0/statistics/tx_bytes"],
                             capture_output=True, text=True).stdout.split()
        return sum(int(x) for x in out)

    def exec_prefix(self, host):
        return ["ip", "netns", "exec", self.ns(host)]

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

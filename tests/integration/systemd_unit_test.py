"""deploy/systemd/ramone-worker@.service: systemd-analyze verify accepts it (with the binary and
environment file pointed into this build), and its ExecStart, expanded as systemd would for
instances 1 and 2 (%H, %i, Environment=, an EnvironmentFile like the one in the unit's comment:
cluster.xml on lo plus secure.xml, certificates for <host>-1 and <host>-2), runs two workers
that complete the analytic job with the in-process run's results. (PID 1 here is not systemd,
so the unit itself is not started.) Without systemd-analyze the instances still run, and the
test then exits 77 (skipped, saying why)."""
import os
import re
import shlex
import shutil
import socket
import subprocess
import sys

from cluster_util import CLUSTER_XML, SECURE_XML, SOURCE, make_certs, start, stop
from harness import check, main

UNIT = os.path.join(SOURCE, "deploy", "systemd", "ramone-worker@.service")
VERIFY = shutil.which("systemd-analyze")


def service_section(text):
    """[Service] key -> list of values, continuation lines joined."""
    text = re.sub(r"\\\n\s*", " ", text)
    section, out = None, {}
    for line in text.splitlines():
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        if line.startswith("["):
            section = line
            continue
        if section == "[Service]" and "=" in line:
            k, v = line.split("=", 1)
            out.setdefault(k, []).append(v)
    return out


def test(env):
    with open(UNIT) as f:
        unit = f.read()
    worker_bin = env.worker
    env_file = env.path("worker.env")
    host = socket.gethostname()
    ids = [f"{host}-1", f"{host}-2"]
    certs = make_certs(env, "certs", *ids)
    with open(env_file, "w") as f:
        f.write(f"""RAMONE_JOB=analytic-rosenbrock
RAMONE_BACKEND=analytic
RAMONE_DOMAIN={env.domain}
RAMONE_SLOTS=1
RAMONE_DDS_INTERFACE=lo
RAMONE_DDS_PEER=127.0.0.1
CYCLONEDDS_URI=file://{CLUSTER_XML},file://{SECURE_XML}
RAMONE_DDS_CERTS={certs}
""")
    local = (unit.replace("/opt/ramone-tune/build/bin/ramone-worker", worker_bin)
             .replace("EnvironmentFile=/etc/ramone-tune/worker.env", f"EnvironmentFile={env_file}"))
    if VERIFY:
        path = env.path("ramone-worker@1.service")
        with open(path, "w") as f:
            f.write(local)
        p = subprocess.run([VERIFY, "verify", path], capture_output=True, text=True)
        check(p.returncode == 0 and not p.stderr.strip(),
              f"systemd-analyze verify: {p.returncode} {p.stdout}{p.stderr}")
        print("systemd-analyze verify: clean")

    svc = service_section(local)
    check(svc["EnvironmentFile"] == [env_file], "EnvironmentFile")
    file_env = dict(l.split("=", 1) for l in open(env_file).read().splitlines() if l)
    workers = []
    for i, wid in zip(("1", "2"), ids):
        def spec(s):
            return s.replace("%H", host).replace("%i", i)
        e = {k: v for k, v in os.environ.items() if not k.startswith(("RAMONE_", "CYCLONEDDS"))}
        for assignment in svc.get("Environment", []):
            k, v = spec(assignment).split("=", 1)
            e[k] = v
        e.update(file_env)  # EnvironmentFile= overrides Environment=
        argv = [re.sub(r"\$\{(\w+)\}", lambda m: e[m.group(1)], spec(a))
                for a in shlex.split(svc["ExecStart"][0])]
        check(argv[0] == worker_bin and argv[argv.index("--id") + 1] == wid, f"ExecStart {argv}")
        check(e["RAMONE_DDS_IDENTITY"] == wid, "the identity is not the worker id")
        workers.append(start(env, argv, f"worker-{i}.log", e))
    ref_json, ref_csv = env.reference()
    coord_env = {k: v for k, v in os.environ.items() if not k.startswith(("RAMONE_", "CYCLONEDDS"))}
    coord_env.update(CYCLONEDDS_URI=file_env["CYCLONEDDS_URI"], RAMONE_DDS_INTERFACE="lo",
                     RAMONE_DDS_CERTS=certs, RAMONE_DDS_IDENTITY="coordinator")
    coord = start(env, env.coordinator_args("units", "--min-workers", "2"), "units.log", coord_env)
    check(coord.wait(timeout=180) == 0, "coordinator failed:\n" + env.log("units.log"))
    for w in workers:
        check(stop(w) == 0, "a unit's worker did not stop cleanly on SIGTERM (KillSignal)")
    check(env.read("units", "results.json") == ref_json, "results.json differs")
    check(env.read("units", "evaluations.csv") == ref_csv, "evaluations.csv differs")
    for wid in ids:
        check(f"worker {wid} joined" in env.log("units.log"), f"{wid} did not join")
    print("two unit instances: identical results with cluster.xml and secure.xml")


if __name__ == "__main__":
    main(test, sys.argv)
    if not VERIFY:
        # The instances ran, but half of what this test shows was not checked: a skip, not a pass.
        print("SKIP: needs systemd-analyze (Debian package systemd): the unit was not verified")
        sys.exit(77)

"""A one-node Slurm cluster of this test's own, on loopback: its own munged (key, socket, pid
and log under a temporary directory), a private slurm.conf (own ports, the node at 127.0.0.1,
state, spool and logs in the same directory), slurmctld and slurmd started with -f. The batch
script deploy/slurm/ramone.sbatch is submitted with sbatch (its state polled until it ends) for the analytic job on two workers
(--ntasks-per-node=2; on a one-node allocation the workers share the coordinator's node) and
its results must equal the in-process run's; then once more with DDS Security (RAMONE_DDS_CERTS:
each step runs with its own identity). The daemons are stopped by their pid files and
the directory removed, also on failure or SIGTERM. Needs root (exit 77: skipped, saying why)."""
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import time

from cluster_util import SOURCE, make_certs
from harness import check, main

JOB_ID = "analytic-rosenbrock"
DAEMONS = ("slurmd", "slurmctld", "munged")


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Cluster:
    def __init__(self, env):
        self.dir = env.path("slurm")
        self.host = socket.gethostname().split(".")[0]
        self.started = []

    def p(self, *parts):
        return os.path.join(self.dir, *parts)

    def up(self):
        for d in ("state", "spool", "log"):
            os.makedirs(self.p(d), exist_ok=True)
        os.chmod(self.dir, 0o700)
        with open(self.p("munge.key"), "wb") as f:
            f.write(os.urandom(1024))
        os.chmod(self.p("munge.key"), 0o600)
        self.daemon("munged", ["munged", "-f", f"--socket={self.p('munge.sock')}",
                               f"--key-file={self.p('munge.key')}",
                               f"--pid-file={self.p('munged.pid')}",
                               f"--log-file={self.p('log', 'munged.log')}",
                               f"--seed-file={self.p('munged.seed')}"])
        ctld, slurmd = free_port(), free_port()
        with open(self.p("slurm.conf"), "w") as f:
            f.write(f"""# one-node test cluster (tests/integration/slurm_test.py)
ClusterName=ramonetest
SlurmctldHost={self.host}(127.0.0.1)
SlurmctldPort={ctld}
SlurmdPort={slurmd}
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket={self.p('munge.sock')}
CredType=cred/munge
StateSaveLocation={self.p('state')}
SlurmdSpoolDir={self.p('spool')}
SlurmctldPidFile={self.p('slurmctld.pid')}
SlurmdPidFile={self.p('slurmd.pid')}
SlurmctldLogFile={self.p('log', 'slurmctld.log')}
SlurmdLogFile={self.p('log', 'slurmd.log')}
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
NodeName={self.host} NodeAddr=127.0.0.1 CPUs={os.cpu_count()} State=UNKNOWN
PartitionName=ramonetest Nodes={self.host} Default=YES MaxTime=10 State=UP
""")
        os.environ["SLURM_CONF"] = self.p("slurm.conf")
        self.daemon("slurmctld", ["slurmctld", "-i", "-f", self.p("slurm.conf")])
        self.daemon("slurmd", ["slurmd", "-f", self.p("slurm.conf")])
        until = time.time() + 60
        while True:
            out = subprocess.run(["sinfo", "-h", "-o", "%t"], capture_output=True, text=True)
            if out.returncode == 0 and out.stdout.strip() == "idle":
                break
            check(time.time() < until, f"the node never became idle: {out.stdout}{out.stderr}\n"
                  + self.logs())
            time.sleep(0.5)

    def daemon(self, name, args):
        self.started.append(name)
        p = subprocess.run(args, capture_output=True, text=True)
        check(p.returncode == 0, f"{name} did not start: {p.stdout}{p.stderr}\n" + self.logs())

    def logs(self):
        out = ""
        for name in ("munged", "slurmctld", "slurmd"):
            path = self.p("log", f"{name}.log")
            if os.path.exists(path):
                with open(path, errors="replace") as f:
                    out += f"--- {name}.log (end)\n" + "".join(f.readlines()[-15:])
        return out

    def down(self):
        """Stops the daemons; returns those still running afterwards."""
        left = []
        for name in DAEMONS:
            if name not in self.started:
                continue
            pid_file = self.p(f"{name}.pid")
            try:
                with open(pid_file) as f:
                    pid = int(f.read().strip())
            except (OSError, ValueError):
                continue
            try:
                os.kill(pid, signal.SIGTERM)
            except ProcessLookupError:
                continue
            until = time.time() + 15
            while os.path.exists(f"/proc/{pid}") and time.time() < until:
                time.sleep(0.1)
            if os.path.exists(f"/proc/{pid}"):
                os.kill(pid, signal.SIGKILL)
                time.sleep(0.5)
            if os.path.exists(f"/proc/{pid}") and "Z" not in open(f"/proc/{pid}/stat").read().split()[2]:
                left.append(f"{name} (pid {pid})")
        self.started = []
        os.environ.pop("SLURM_CONF", None)
        return left


def wait_job(job_id, timeout):
    """Polls the job's state until it ends (quicker than sbatch --wait's growing sleeps)."""
    until = time.time() + timeout
    while time.time() < until:
        out = subprocess.run(["scontrol", "-o", "show", "job", job_id], capture_output=True,
                             text=True).stdout
        m = re.search(r"JobState=(\S+)", out)
        state = m.group(1) if m else "UNKNOWN"
        if state not in ("PENDING", "CONFIGURING", "RUNNING", "COMPLETING", "UNKNOWN"):
            rc = re.search(r"ExitCode=(\d+):", out)
            return state, int(rc.group(1)) if rc else -1
        time.sleep(0.3)
    raise AssertionError(f"Slurm job {job_id} not done after {timeout} s")


def submit(env, cluster, name, **extra):
    """sbatch ramone.sbatch for the job into <tmp>/<name>; the job's output once it ended."""
    job_env = dict(os.environ, RAMONE_HOME=SOURCE, RAMONE_BIN=os.path.dirname(env.coordinator),
                   RAMONE_BACKEND="analytic", RAMONE_DOMAIN=str(env.domain),
                   RAMONE_TASK_TIMEOUT="5")
    for k in ("RAMONE_DDS_CERTS", "RAMONE_DDS_INTERFACE", "CYCLONEDDS_URI"):
        job_env.pop(k, None)
    job_env.update(extra)
    sbatch = subprocess.run(
        ["sbatch", "--parsable", "--nodes=1", "--ntasks-per-node=2",
         f"--output={env.path(name + '-%j.out')}", "--chdir", SOURCE,
         os.path.join(SOURCE, "deploy", "slurm", "ramone.sbatch"), env.job, env.path(name)],
        capture_output=True, text=True, env=job_env, timeout=60)
    check(sbatch.returncode == 0, f"sbatch: {sbatch.returncode} {sbatch.stderr}\n" + cluster.logs())
    job_id = sbatch.stdout.strip().split(";")[0]
    state, rc = wait_job(job_id, 240)
    job_out = ""
    if os.path.exists(env.path(f"{name}-{job_id}.out")):
        job_out = env.log(f"{name}-{job_id}.out")
    check(state == "COMPLETED" and rc == 0, f"job {job_id}: {state}, exit code {rc}\n{job_out}\n"
          + cluster.logs())
    check("coordinator on" in job_out and "2 analytic worker(s)" in job_out, job_out)
    check("worker worker-0 joined" in job_out and "worker worker-1 joined" in job_out,
          "the Slurm-started workers did not join:\n" + job_out)
    return job_id, job_out


def test(env):
    ref_json, ref_csv = env.reference()
    cluster = Cluster(env)
    env.cluster = cluster
    t0 = time.time()
    cluster.up()
    t1 = time.time()
    job_id, out = submit(env, cluster, "run")
    t2 = time.time()
    check("secure.xml" not in out, "the plain job ran with DDS Security")
    check(env.read("run", "results.json") == ref_json, "results.json differs under Slurm")
    check(env.read("run", "evaluations.csv") == ref_csv, "evaluations.csv differs under Slurm")
    print(f"Slurm job {job_id}: identical to the in-process run (cluster up in {t1 - t0:.1f} s, "
          f"job submitted and done in {t2 - t1:.1f} s)")
    # The same with DDS Security: every step with its own identity (worker-<rank>, coordinator).
    certs = make_certs(env, "certs", "worker-0", "worker-1")
    job_id, out = submit(env, cluster, "secure", RAMONE_DDS_CERTS=certs)
    check("secure.xml" in out, "the secured job's processes did not use secure.xml")
    check(env.read("secure", "results.json") == ref_json, "results.json differs, Slurm + security")
    check(env.read("secure", "evaluations.csv") == ref_csv, "evaluations.csv differs, secured")
    print(f"Slurm job {job_id} with DDS Security: identical")


def with_cluster(env):
    signal.signal(signal.SIGTERM, lambda *_: sys.exit("slurm_test: terminated"))
    try:
        test(env)
    finally:
        if hasattr(env, "cluster"):
            left = env.cluster.down()
            check(not left, f"daemons of this test still running: {left}")


def skip_reason():
    if os.geteuid() != 0:
        return "needs root (its own munged, slurmctld and slurmd); CI runs as root"
    for tool in ("munged", "slurmctld", "slurmd", "sbatch", "sinfo", "scontrol"):
        if shutil.which(tool) is None:
            return f"needs {tool} (Debian packages slurm-wlm, munge)"
    return None


if __name__ == "__main__":
    reason = skip_reason()
    if reason:
        print(f"SKIP: {reason}")
        sys.exit(77)
    main(with_cluster, sys.argv)

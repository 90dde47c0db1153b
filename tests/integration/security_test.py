"""DDS Security (deploy/cyclonedds/secure.xml, scripts/make-certs): a secured job on two
certified workers completes with the results of the in-process run, while on the same domain
  - a worker without a certificate (plain loopback config) never receives a task,
  - an intruder without a certificate floods garbage and forged results, none of which arrives,
  - a worker with a certificate of another CA is rejected,
  - the read-only monitor identity reads the tasks but may not create a result writer.
Nothing of theirs is accepted: the coordinator counts no malformed, unknown, foreign or
impostor sample at all (without security, the noise test shows all of them counted)."""
import sys
import time

from cluster_util import (make_certs, plain_environ, probe_binary, secure_environ, start,
                          start_worker, stop)
from harness import check, final_counts, main

JOB_ID = "analytic-rosenbrock"


def test(env):
    ref_json, ref_csv = env.reference()
    certs = make_certs(env, "certs", "w1", "w2")
    other_ca = make_certs(env, "other-ca", "w3", ca_name="another CA")

    # Outsiders first, so that they are there for the whole run.
    nocert = start_worker(env, "nocert", JOB_ID, plain_environ())
    foreign_ca = start_worker(env, "w3", JOB_ID, secure_environ(other_ca, "w3"))
    intruder = start(env, [env.intruder, "--domain", str(env.domain), "--job", JOB_ID,
                           "--seconds", "60"], "intruder.log", plain_environ())
    monitor = start(env, [probe_binary(env), "--domain", str(env.domain), "--job", JOB_ID,
                          "--mode", "watch", "--seconds", "60"], "monitor.log",
                    secure_environ(certs, "monitor"), stdout=open(env.path("monitor.out"), "wb"))
    refused = start(env, [probe_binary(env), "--domain", str(env.domain), "--job", JOB_ID,
                          "--mode", "publish", "--seconds", "20"], "publish.log",
                    secure_environ(certs, "monitor"))
    workers = [start_worker(env, w, JOB_ID, secure_environ(certs, w)) for w in ("w1", "w2")]

    t0 = time.time()
    coord = start(env, env.coordinator_args("secure", "--min-workers", "2"), "secure.log",
                  secure_environ(certs, "coordinator"))
    check(coord.wait(timeout=180) == 0, "secured coordinator failed:\n" + env.log("secure.log"))
    elapsed = time.time() - t0
    log = env.log("secure.log")
    check(env.read("secure", "results.json") == ref_json, "results.json differs when secured")
    check(env.read("secure", "evaluations.csv") == ref_csv, "evaluations.csv differs when secured")
    counts = final_counts(log)
    for name in ("malformed", "unknown", "foreign", "impostors"):
        check(counts[name] == 0, f"something of an outsider arrived ({name}): {counts}")
    check(counts["live workers"] == 2, f"expected the two certified workers only: {counts}")
    for wid in ("nocert", "w3"):
        check(f"worker {wid} joined" not in log, f"the coordinator accepted worker {wid}")

    check(refused.wait(timeout=30) == 3, "the monitor created a result writer:\n" +
          env.log("publish.log"))
    check("result writer refused" in env.log("publish.log"), env.log("publish.log"))

    for p in (nocert, foreign_ca, *workers):
        check(stop(p) == 0, "a worker did not shut down cleanly")
    for p in (intruder, monitor):
        p.kill()
        p.wait()
    for wid in ("nocert", "w3"):
        wlog = env.log(f"worker-{wid}.log")
        check("coordinator found" not in wlog, f"worker {wid} found the coordinator:\n{wlog}")
        check("shut down after 0 result(s)" in wlog, f"worker {wid} evaluated tasks:\n{wlog}")
    for wid in ("w1", "w2"):
        check("coordinator found" in env.log(f"worker-{wid}.log"), f"{wid} never found it")
    seen = env.read("monitor.out").decode().splitlines()
    check(len(seen) > 0, "the monitor (read-only identity) read no task")
    check(all(l.split()[1] in ("w1", "w2") for l in seen), "a task went to an outsider")
    print(f"secured run identical in {elapsed:.1f} s; monitor read {len(seen)} task(s); "
          f"outsiders got nothing; {counts}")


if __name__ == "__main__":
    main(test, sys.argv)

"""DDS Security: a worker certified as w1 publishes status, departures and results under w2's
id. It learns w2's task ids from a colluding monitor (the read-only identity, which may read
every task) and answers each at once with a cost of -1e300, long before w2's walking episode is
done, so a coordinator that believed worker ids would take them. The coordinator binds w2 to
the participant that announced it (and that owns the reader of w2's task partition, which only
w2's certificate may create) and drops the rest: the run completes with the results of the
in-process run, and the forgeries are counted as impostors.

With one certificate per worker (scripts/make-certs w1 w2) the permissions let w1 read tasks and
write results only in its own partition: the forger's result writer in w2's partition is refused
by DDS Security (it then answers from w1's partition, and the coordinator, which takes a result
under an id only from that id's partition, drops every answer), and a real ramone-worker started
with w1's certificate under w2's id cannot open w2's task or result partition and exits 1."""
import os
import subprocess
import sys

from cluster_util import make_certs, probe_binary, secure_environ, start, start_worker, stop
from harness import check, final_counts, main

JOB_ID = "sim-short"


def test(env):
    # sim-short with five generations instead of two: a few seconds of episodes, so that the
    # forger has w2's tasks to answer even when its secured discovery is slow to complete.
    with open(os.path.join(os.path.dirname(os.path.abspath(__file__)), "sim-short.textproto")) as f:
        job = f.read().replace("stop { max_evaluations: 16 }", "stop { max_evaluations: 40 }")
    assert "max_evaluations: 40" in job
    env.job = env.path("sim-longer.textproto")
    with open(env.job, "w") as f:
        f.write(job)
    ref_json, ref_csv = env.reference()
    certs = make_certs(env, "certs", "w1", "w2")
    probe = probe_binary(env)
    # The colluding pair, ready before the workers announce: the forger may even be first to
    # announce w2, and must still lose the id to the real w2.
    watch = start(env, [probe, "--domain", str(env.domain), "--job", JOB_ID, "--mode", "watch",
                        "--seconds", "120"], "watch.log", secure_environ(certs, "monitor"),
                  stdout=subprocess.PIPE)
    forge = start(env, [probe, "--domain", str(env.domain), "--job", JOB_ID, "--mode", "forge",
                        "--as", "w2", "--seconds", "120"], "forge.log",
                  secure_environ(certs, "w1"), stdin=watch.stdout,
                  stdout=open(env.path("forge.out"), "wb"))
    watch.stdout.close()
    workers = [start_worker(env, w, JOB_ID, secure_environ(certs, w), backend="sim")
               for w in ("w1", "w2")]
    coord = start(env, env.coordinator_args("forged", "--min-workers", "2"), "forged.log",
                  secure_environ(certs, "coordinator"))
    check(coord.wait(timeout=180) == 0, "coordinator failed:\n" + env.log("forged.log"))
    for w in workers:
        check(stop(w) == 0, "a worker did not shut down cleanly")
    for p in (forge, watch):
        p.terminate()
        p.wait(timeout=10)
    log = env.log("forged.log")
    counts = final_counts(log)
    flog = env.log("forge.log")
    check("forged" in flog, f"the forger did not report:\n{flog}")
    forged = int(flog.split("forged ")[1].split()[0])
    matched = int(flog.rsplit("matched readers ", 1)[1].split()[0])
    check(matched >= 1, f"the forger's writers never matched the coordinator:\n{flog}")
    check(forged >= 1, f"the forger saw none of w2's tasks:\n{flog}\n{env.log('watch.log')}")
    check(counts["impostors"] >= 1, f"no forgery counted: {counts}")
    check(env.read("forged", "results.json") == ref_json, "results.json differs under forgery")
    check(env.read("forged", "evaluations.csv") == ref_csv,
          "evaluations.csv differs under forgery")
    check("worker w2 joined" in log, "w2 never joined")
    check("shut down after 0 result(s)" not in env.log("worker-w2.log"), "w2 did no work")
    check("result writer in w2's partition refused" in flog,
          f"w1's certificate was allowed to write results in w2's partition:\n{flog}")
    print(f"forger sent {forged} result(s) as w2; identical; {counts}")
    claim_with_wrong_certificate(env, certs)


def claim_with_wrong_certificate(env, certs):
    """A real worker with w1's certificate that claims w2's id: DDS Security refuses its task
    reader (or result writer) in w2's partition, so it exits 1 without serving anything."""
    impostor = start_worker(env, "w2", JOB_ID, secure_environ(certs, "w1"))
    rc = impostor.wait(timeout=60)
    wlog = env.log("worker-w2.log")
    check(rc == 1, f"a worker with w1's certificate ran as w2 (exit {rc}):\n{wlog}")
    check("ramone/sim-short/w2" in wlog or "Not Allowed" in wlog.replace("not allowed", "Not Allowed"),
          f"the refusal does not name the partition or the security check:\n{wlog}")
    print(f"w1's certificate as worker w2: exit {rc}: {wlog.strip().splitlines()[-1]}")


if __name__ == "__main__":
    main(test, sys.argv)

"""Forged robot trials from a foreign DDS participant to a real robot worker on the emulator
(`ramone-worker --backend robot --emulator --auto-confirm`): ungated gains with a gate record
claiming they passed, a 1e6 s duration, gains of 1e300, a gate record for other settings, a
1e6 s stall rule, 50 m/s, a step recovery and a start push above the worker's limits, a co-design
task, a foot placement that is no FootPlacementSpeed and a restart the worker does not allow.
Each comes back refused, naming why, and no trial starts for any of them: the emulator counts
no ENABLE. The same task unforged, sent last, runs (one ENABLE), so the worker refuses the
forgeries, not everything."""
import os
import signal
import subprocess
import sys

from harness import check, main

EXPECTED = {
    101: "do not pass the sim-gate on this worker",
    102: "episode.duration_s",
    103: "task.x k_hip",
    104: "the sim-gate is for another episode (episode.duration_s differs)",
    105: "episode.stall_time_s",
    106: "task.speed",
    107: "episode.step_recovery",
    108: "episode.start_push",
    109: "task.codesign",
    110: "episode.foot_placement",
    111: "episode.restart_max_speed",
}


def test(env):
    bindir = os.path.dirname(env.worker)
    emu_bin = os.path.join(bindir, "ramone-robot-emulator")
    forger = os.path.join(os.path.dirname(env.intruder), "robot_task_forger")
    e = subprocess.Popen([emu_bin, "--port", "0"], stdout=subprocess.PIPE,
                         stderr=open(env.path("emulator.log"), "w"), text=True)
    env.children.append(e)
    line = e.stdout.readline()
    check(line.startswith("listening on 127.0.0.1:"), f"emulator said {line!r}")
    port = line.strip().rsplit(":", 1)[1]
    job = "robot-forged"
    robot = env.start([env.worker, "--backend", "robot", "--robot", f"udp://127.0.0.1:{port}",
                       "--emulator", "--auto-confirm", "--domain", str(env.domain), "--job", job,
                       "--id", "robot-0"], "worker-robot.log")
    p = subprocess.run([forger, "--domain", str(env.domain), "--job", job, "--worker", "robot-0",
                        "--control", "--timeout", "150"], capture_output=True, text=True,
                       timeout=200)
    robot.send_signal(signal.SIGTERM)
    rc = robot.wait(timeout=20)
    e.send_signal(signal.SIGTERM)
    e.wait(timeout=10)
    wlog = env.log("worker-robot.log")
    check(p.returncode == 0, f"forger exited {p.returncode}:\n{p.stdout}{p.stderr}\n{wlog}")
    check(rc == 0, f"robot worker exited with {rc}:\n{wlog}")
    results = {}
    for l in p.stdout.splitlines():
        if l.startswith("result "):
            head, error = l.split(" error=", 1)
            _, tid, aborted = head.split()
            results[int(tid)] = (aborted == "aborted=1", error)
    check(sorted(results) == sorted(list(EXPECTED) + [199]), f"results: {results}")
    for tid, says in EXPECTED.items():
        aborted, error = results[tid]
        check(error.startswith("refused: ") and says in error,
              f"task {tid}: expected a refusal naming {says!r}, got {error!r}")
        check(not aborted, f"task {tid} was aborted (so it started): {error}")
        check(f"task {tid} refused" in wlog, f"task {tid}'s refusal is not logged:\n{wlog}")
    aborted, error = results[199]
    check(error == "", f"the unforged task was refused: {error}")
    elog = open(env.path("emulator.log")).read()
    # One ENABLE: the unforged task's trial (aborted or not, it started); none for a forgery.
    check(", 1 enables" in elog, f"the emulator did not see exactly one trial:\n{elog}")
    print(f"forged robot tasks: {len(EXPECTED)} refused, no trial started for them; the unforged "
          f"task ran ({'aborted' if aborted else 'completed'})")


if __name__ == "__main__":
    main(test, sys.argv)

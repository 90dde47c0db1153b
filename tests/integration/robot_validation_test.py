"""The robot stage of a job against the emulator: a sim worker and a robot worker together.
The sweep's episodes and the sim-gate go to the sim worker only, the gated robot trials to the
robot worker only; a blackout past the watchdog in the first trial aborts it (motors off), the
coordinator runs it again and nothing is lost (two trials in results.json, both walking); the
table of simulated against measured CoT and speed error is in results.json and the report; every
trial's trace and events are in the run directory."""
import csv
import json
import os
import signal
import subprocess
import sys

from harness import check, final_counts, main

HERE = os.path.dirname(os.path.abspath(__file__))


def test(env):
    env.job = os.path.join(HERE, "robot-short.textproto")
    emu_bin = os.path.join(os.path.dirname(env.worker), "ramone-robot-emulator")
    out = env.path("run")
    traces = os.path.join(out, "robot-traces")
    os.makedirs(traces)
    # Real time, so that a 7 s trial outlasts the sim workers' 5 s task deadline (the robot
    # tasks have their own, robot_validation.task_timeout_s). A 50 ms blackout of the states
    # 1 s into the first trial: past the 10 ms watchdog.
    e = subprocess.Popen([emu_bin, "--port", "0", "--time-scale", "1", "--blackout-at", "1.0",
                          "--blackout-for", "0.05", "--blackout-trials", "1"],
                         stdout=subprocess.PIPE, stderr=open(env.path("emulator.log"), "w"),
                         text=True)
    env.children.append(e)
    line = e.stdout.readline()
    check(line.startswith("listening on 127.0.0.1:"), f"emulator said {line!r}")
    port = line.strip().rsplit(":", 1)[1]
    sim = env.start_worker("sim-0", "robot-short", backend="sim")
    robot = env.start([env.worker, "--backend", "robot", "--robot", f"udp://127.0.0.1:{port}",
                       "--auto-confirm", "--trace-dir", traces, "--domain", str(env.domain),
                       "--job", "robot-short", "--id", "robot-0"], "worker-robot-0.log")
    log = env.run_coordinator("run", "--min-workers", "2", timeout=240)
    for p in (sim, robot):
        p.send_signal(signal.SIGTERM)
        p.wait(timeout=20)
    e.send_signal(signal.SIGTERM)
    e.wait(timeout=10)

    results = json.loads(env.read("run", "results.json"))
    check("robot" in results and len(results["robot"]) == 1, f"no robot stage: {results}")
    r = results["robot"][0]
    check(r["gate"]["passed"], f"the sim-gate did not pass: {r['gate']}")
    check(r["trials_run"] == 2, f"{r['trials_run']} trials in results.json, expected 2")
    check(r["trials_walking"] == 2, f"robot trials: {r['trials']}")
    for t in r["trials"]:
        check(t["worker"] == "robot-0", f"a robot trial ran on {t['worker']}")
        check(not t["episode"]["aborted"], f"an aborted trial counted: {t}")
    # The emulator is the model: measured and simulated CoT agree within the link's timing.
    sim_cot, robot_cot = r["sim_cot"], r["robot_cot_mean"]
    check(abs(robot_cot - sim_cot) <= 0.05 * sim_cot, f"CoT robot {robot_cot} vs sim {sim_cot}")
    check(abs(r["robot_speed_error_mean"] - r["sim_speed_error"]) <= 0.03,
          f"speed error robot {r['robot_speed_error_mean']} vs sim {r['sim_speed_error']}")
    counts = final_counts(log)
    check(counts.get("aborted", 0) >= 1, f"the blackout did not abort a trial: {counts}")
    # No deadline missed: a 7 s trial is not held to the sim workers' 5 s.
    check(counts.get("missed", -1) == 0, f"a deadline was missed: {counts}")

    with open(os.path.join(out, "evaluations.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    kinds = [row["kind"] for row in rows]
    check(kinds.count("gate") == 1 and kinds.count("robot") == 2, f"kinds {kinds}")
    # The sim worker took the sweep and the gate, never a robot trial; the robot worker took
    # only robot trials.
    rlog = env.log("worker-robot-0.log")
    check("refused" not in rlog, f"the robot worker refused a task:\n{rlog}")

    # Every trial's trace, the aborted one too, with its events and why it ended.
    events = sorted(n for n in os.listdir(traces) if n.endswith("_events.csv"))
    check(len(events) >= 3, f"trace files {os.listdir(traces)}")
    text = "".join(open(os.path.join(traces, n)).read() for n in events)
    check("watchdog" in text.lower(), f"no watchdog event in the traces:\n{text}")
    for t in r["trials"]:
        check(os.path.exists(os.path.join(traces, t["trace"])), f"missing {t['trace']}")
    plot = subprocess.run([os.path.join(HERE, "..", "..", "scripts", "plot_trace"),
                           os.path.join(traces, r["trials"][0]["trace"]), "--snapshots", "4",
                           "--out", env.path("trial")], capture_output=True, text=True,
                          timeout=120)
    check(plot.returncode == 0, f"plot_trace failed: {plot.stderr}")

    report = subprocess.run([os.path.join(HERE, "..", "..", "scripts", "report"), out,
                             "--episode", os.path.join(os.path.dirname(env.worker),
                                                       "ramone-episode"),
                             "--gait-speeds", "0.4", "--duration", "2"],
                            capture_output=True, text=True, timeout=240)
    check(report.returncode == 0, f"report failed: {report.stderr}")
    page = open(os.path.join(out, "report.html")).read()
    check("Robot stage: simulated against measured" in page, "no robot table in the report")
    for line in log.splitlines():
        if "aborted on" in line:
            print(line.split("] ", 2)[-1])
    print(f"robot stage: gate passed, 2 trials walking, CoT robot {robot_cot:.4f} vs sim "
          f"{sim_cot:.4f}; {counts}")


if __name__ == "__main__":
    main(test, sys.argv)

"""The robot stage of a job against the emulator: a sim worker and a robot worker together.
The sweep's episodes and the sim-gate go to the sim worker only, the gated robot trials to the
robot worker only; a blackout past the watchdog in the first trial aborts it (motors off), the
coordinator runs it again and nothing is lost (two trials in results.json, both walking); the
table of simulated against measured CoT and speed error is in results.json and the report; every
trial's trace and events, the aborted one's too, reach the coordinator's run directory with the
results over DDS: the robot worker runs in a directory of its own, without --trace-dir, and
writes no file."""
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
    # The robot's computer: another working directory, no path into the run directory.
    robot_pc = env.path("robot-pc")
    os.makedirs(robot_pc)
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
    robot = subprocess.Popen([env.worker, "--backend", "robot", "--robot",
                              f"udp://127.0.0.1:{port}", "--emulator", "--auto-confirm", "--domain",
                              str(env.domain), "--job", "robot-short", "--id", "robot-0"],
                             cwd=robot_pc, stdout=open(env.path("worker-robot-0.log"), "wb"),
                             stderr=subprocess.STDOUT)
    env.children.append(robot)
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

    # Every trial's trace, the aborted one too, with its events and why it ended: carried back
    # with the results and written by the coordinator; the robot worker wrote nothing.
    check(os.listdir(robot_pc) == [], f"the robot worker wrote files: {os.listdir(robot_pc)}")
    check(os.path.isdir(traces), f"no robot-traces in the run directory: {os.listdir(out)}")
    aborted = r["aborted_trials"]
    check(len(aborted) >= 1 and all(a["episode"]["aborted"] for a in aborted),
          f"the aborted trial is not listed: {aborted}")
    listed = r["trials"] + aborted
    files = sorted(os.listdir(traces))
    check(len(files) == 2 * len(listed), f"trace files {files} for {len(listed)} trials")
    watchdog_events = 0
    for t in listed:
        check(t["trace"].startswith("robot-traces/") and t["trace_row_stride"] == 1,
              f"trial entry {t}")
        with open(os.path.join(out, t["trace"]), newline="") as f:
            samples = list(csv.DictReader(f))
        with open(os.path.join(out, t["events"]), newline="") as f:
            events = list(csv.DictReader(f))
        check(len(samples) == t["trace_rows"] and len(samples) >= 1,
              f"{t['trace']}: {len(samples)} rows, results.json says {t['trace_rows']}")
        times = [float(row["t"]) for row in samples]
        check(all(b >= a for a, b in zip(times, times[1:])), f"{t['trace']}: time goes back")
        check(all(float(row["bus_voltage"]) > 40 for row in samples), f"{t['trace']}: voltage")
        # The control loop's timing per cycle: measured (not nan) and never early.
        late = [float(row["cycle_late_s"]) for row in samples]
        check(all(x >= 0 for x in late), f"{t['trace']}: cycle_late_s missing or negative")
        check(events and events[-1]["event"] == "end", f"{t['events']}: no end row: {events}")
        check(all(t["trace_rows"] == 0 or len(row) == len(samples[0]) for row in samples),
              f"{t['trace']}: rows of different lengths")
        if t["episode"]["aborted"]:
            # The blackout's watchdog (a stall of the loaded machine may abort another attempt
            # through the emulator's own command watchdog: a robot fault).
            watchdog_events += sum(e["event"] == "watchdog" for e in events)
            check(events[-1]["detail"].startswith("aborted"), f"{t['events']}: {events[-1]}")
        else:
            check(events[-1]["detail"] == "completed", f"{t['events']}: {events[-1]}")
            # A completed 7 s trial at 1 kHz: its last row is at the end of the episode.
            check(times[-1] > 6.9, f"{t['trace']}: ends at {times[-1]} s")
    check(watchdog_events >= 1, f"no watchdog event in the aborted trials' traces: {aborted}")
    sizes = [(os.path.getsize(os.path.join(out, t["trace"])), t["trace_rows"]) for t in listed]
    print(f"traces in the run directory (bytes, rows): {sizes}")
    plot = subprocess.run([os.path.join(HERE, "..", "..", "scripts", "plot_trace"),
                           os.path.join(out, r["trials"][0]["trace"]), "--snapshots", "4",
                           "--out", env.path("trial")], capture_output=True, text=True,
                          timeout=120)
    check(plot.returncode == 0, f"plot_trace failed: {plot.stderr}")

    # The loop's timing from the traces: one row per trial listed, and the pooled figures.
    timing = subprocess.run([os.path.join(HERE, "..", "..", "scripts", "robot-timing"), out,
                             "--out", env.path("timing.md")], capture_output=True, text=True,
                            timeout=60)
    check(timing.returncode == 0, f"robot-timing failed: {timing.stderr}")
    table = open(env.path("timing.md")).read().splitlines()
    check(len(table) == 2 + len(listed) + 2, f"robot-timing table:\n{timing.stdout}")
    check("all trials that counted" in table[-2] and "aborted ones included" in table[-1],
          f"robot-timing table:\n{timing.stdout}")
    print(table[-2])
    # What each trial did, from its trace: a row per counted trial and per aborted attempt.
    trials = subprocess.run([os.path.join(HERE, "..", "..", "scripts", "robot-trials"), out],
                            capture_output=True, text=True, timeout=60)
    check(trials.returncode == 0, f"robot-trials failed: {trials.stderr}")
    rows = [l for l in trials.stdout.splitlines() if l.startswith("| 0.4 |")]
    check(len(rows) == len(listed) and sum("| walking |" in l for l in rows) == 2,
          f"robot-trials:\n{trials.stdout}")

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

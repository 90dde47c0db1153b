"""The robot worker's and the emulator's command lines: bad ones exit 2 naming the option, a
robot that does not answer exits 1, --auto-confirm without --emulator (or --emulator with an
address that is not loopback) exits 2, and a robot worker connected to the emulator (loopback,
--emulator --auto-confirm) runs and ends cleanly on SIGTERM with the motors never enabled."""
import os
import signal
import subprocess
import sys
import time

from harness import check, main


def expect(args, code, word):
    p = subprocess.run(args, capture_output=True, text=True, timeout=30)
    out = p.stdout + p.stderr
    check(p.returncode == code, f"{args[1:]}: exit {p.returncode}, expected {code}:\n{out}")
    check(word in out, f"{args[1:]}: message does not name {word}:\n{out}")


def test(env):
    w = env.worker
    emu = os.path.join(os.path.dirname(w), "ramone-robot-emulator")
    expect([emu], 2, "--port")
    expect([emu, "--port", "0", "--loss", "1.5"], 2, "loss")
    expect([emu, "--port", "0", "--time-scale", "0"], 2, "time_scale")
    expect([emu, "--port", "0", "--angle-noise", "-1"], 2, "angle_noise")
    expect([w, "--backend", "robot"], 2, "--robot")
    expect([w, "--backend", "robot", "--robot", "tcp://127.0.0.1:9"], 2, "udp://")
    expect([w, "--backend", "robot", "--robot", "udp://127.0.0.1:0"], 2, "port")
    expect([w, "--backend", "robot", "--robot", "udp://127.0.0.1:9", "--slots", "2"], 2,
           "--slots")
    # The emulator's privileges are not the robot's word: --auto-confirm needs --emulator, and
    # --emulator a loopback address (both refused before any packet is sent).
    expect([w, "--backend", "robot", "--robot", "udp://127.0.0.1:9", "--auto-confirm"], 2,
           "--auto-confirm needs --emulator")
    expect([w, "--backend", "robot", "--robot", "udp://192.0.2.7:9", "--emulator",
            "--auto-confirm"], 2, "not a loopback address")
    # The trial limits are the worker's own; bad ones are a bad command line.
    expect([w, "--backend", "robot", "--robot", "udp://127.0.0.1:9", "--max-duration", "1e9"], 2,
           "--max-duration")
    expect([w, "--backend", "robot", "--robot", "udp://127.0.0.1:9", "--min-speed", "2"], 2,
           "--min-speed")
    expect([w, "--backend", "robot", "--robot", "udp://127.0.0.1:9", "--max-gains", "1,2,-5,4"],
           2, "--min-gains/--max-gains")
    # Nobody listens on this port: the worker cannot reach the robot.
    expect([w, "--backend", "robot", "--robot", "udp://127.0.0.1:9", "--emulator",
            "--auto-confirm"], 1, "cannot reach the robot")

    e = subprocess.Popen([emu, "--port", "0", "--time-scale", "2"], stdout=subprocess.PIPE,
                         stderr=open(env.path("emulator.log"), "w"), text=True)
    try:
        line = e.stdout.readline()
        check(line.startswith("listening on 127.0.0.1:"), f"emulator said {line!r}")
        port = line.strip().rsplit(":", 1)[1]
        p = env.start([w, "--backend", "robot", "--robot", f"udp://127.0.0.1:{port}",
                       "--emulator", "--auto-confirm", "--domain", str(env.domain), "--job",
                       "robot-cli"],
                      "worker-robot.log")
        time.sleep(1.5)
        check(p.poll() is None, "robot worker exited:\n" + env.log("worker-robot.log"))
        p.send_signal(signal.SIGTERM)
        rc = p.wait(timeout=10)
        log = env.log("worker-robot.log")
        check(rc == 0, f"robot worker exited with {rc}:\n{log}")
        check("connected to 127.0.0.1:" in log and "(emulator)" in log, log)
    finally:
        e.send_signal(signal.SIGTERM)
        e.wait(timeout=10)
    elog = open(env.path("emulator.log")).read()
    check("0 enables" in elog, f"the emulator was enabled without a trial:\n{elog}")
    print("robot command lines: bad ones refused with 2, unreachable robot 1, emulator link ok")


if __name__ == "__main__":
    main(test, sys.argv)

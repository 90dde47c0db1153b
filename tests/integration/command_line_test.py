"""Bad command lines exit with code 2 and name the option; a worker ends cleanly (code 0) on
SIGTERM and on SIGINT."""
import os
import signal
import subprocess
import sys
import time

from harness import check, main


def expect_bad(args, word):
    p = subprocess.run(args, capture_output=True, text=True, timeout=30)
    out = p.stdout + p.stderr
    check(p.returncode == 2, f"{args[1:]}: exit {p.returncode}, expected 2:\n{out}")
    check(word in out, f"{args[1:]}: message does not name {word}:\n{out}")


def test(env):
    w, c = env.worker, env.coordinator
    expect_bad([w], "--backend")
    expect_bad([w, "--backend", "robot"], "--backend")
    expect_bad([w, "--backend", "analytic", "--slots", "0"], "--slots")
    expect_bad([w, "--backend", "analytic", "--domain", "300"], "--domain")
    expect_bad([w, "--backend", "analytic", "--job", "a/b"], "--job")
    expect_bad([w, "--backend", "analytic", "--id", "x*"], "--id")
    expect_bad([c, "--config", env.job, "--out", env.path("x"), "--spawn-workers", "99"],
               "--spawn-workers")
    expect_bad([c, "--config", env.job, "--out", env.path("x"), "--task-timeout", "0"],
               "--task-timeout")
    expect_bad([c, "--config", env.job, "--out", env.path("x"), "--tasks-per-slot", "0"],
               "--tasks-per-slot")
    expect_bad([c, "--config", env.job, "--out", env.path("x"), "--spawn-workers", "1",
                "--local-threads", "2"], "--local-threads")
    # A refused command line changes nothing on disk: --out is not created.
    out = env.path("untouched")
    expect_bad([c, "--config", env.job, "--out", out, "--local-threads", "2", "--min-workers",
                "1"], "--local-threads")
    check(not os.path.exists(out), "--out was created by a refused command line")
    # Configs that are not regular files, and a sample of the range table's refusals (every
    # field is walked in-process by tests/coordinator/job_config_test.cc).
    expect_bad([c, "--config", "/dev/zero", "--out", out], "/dev/zero: is not a regular file")
    expect_bad([c, "--config", env.tmp, "--out", out], "is a directory")
    for name, text, word in [
            ("step", "model { time_step: 1e6 }", "model.time_step = 1000000"),
            ("period", "episode { control_period_s: 0.0003 }", "episode.control_period_s"),
            ("speeds", "speeds: [5]", "speeds[0] = 5"),
            ("mass", "model { main_body_mass: nan }", "model.main_body_mass = nan"),
            ("noise", "robustness { encoder_noise { min: 0 max: inf } }",
             "robustness.encoder_noise.max")]:
        path = env.path(name + ".textproto")
        with open(path, "w") as f:
            f.write(text + "\n")
        expect_bad([c, "--config", path, "--out", out], word)
    check(not os.path.exists(out), "--out was created by a refused config")
    for sig in (signal.SIGTERM, signal.SIGINT):
        p = env.start_worker(f"sig{int(sig)}", "cli-job")
        time.sleep(0.5)
        p.send_signal(sig)
        rc = p.wait(timeout=5)
        check(rc == 0, f"worker exited with {rc} on {sig.name}")
        check("shut down after 0 result(s)" in env.log(f"worker-sig{int(sig)}.log"),
              f"no clean shutdown on {sig.name}")
    print("command lines: bad ones refused with 2, signals end workers cleanly")


if __name__ == "__main__":
    main(test, sys.argv)

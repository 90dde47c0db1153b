"""Two of three workers SIGKILLed mid-run, and a worker that hangs (SIGSTOP) mid-run: the run
completes with the results of an undisturbed run."""
import signal
import sys

from harness import check, main

JOB_ID = "analytic-rosenbrock"


def killed(env, ref):
    counts = env.disturbed_run("killed", ref, JOB_ID, workers=3, disturbed=2, rows=1500,
                               sig=signal.SIGKILL)
    check(counts["reassigned"] >= 1, f"the killed workers' tasks were not reassigned: {counts}")
    print(f"two of three killed: identical; {counts}")


def hung(env, ref):
    counts = env.disturbed_run("hung", ref, JOB_ID, workers=2, disturbed=1, rows=1500,
                               sig=signal.SIGSTOP)
    print(f"one of two hung: identical; {counts}")


def test(env):
    ref = env.reference()
    killed(env, ref)
    hung(env, ref)


if __name__ == "__main__":
    main(test, sys.argv)

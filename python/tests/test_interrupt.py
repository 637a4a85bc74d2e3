"""Ctrl-C from outside: a real SIGINT to a Python process running a long run ends the run
through the engine's interrupt request, keeps the points computed so far and leaves the
interpreter usable."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time

# Millions of tiny steps: far longer than the wait before the signal.
LONG = "min=-1, max=3, ds=1e-7, ds_max=1e-7, ds_min=1e-9, max_steps=10**9"

SCRIPT = f"""
import json, sys, time
import bifurcar

model = bifurcar.problem("duffing")
print("running", flush=True)
started = time.perf_counter()
try:
    if sys.argv[1] == "family":
        bifurcar.family(model, "sigma", "k", [0.2, 0.3], {LONG})
    else:
        bifurcar.continuation(model, "sigma", direction=sys.argv[1], {LONG})
except bifurcar.Interrupted as e:
    stopped = time.perf_counter() - started
    members = e.branch if isinstance(e.branch, list) else [e.branch]
    again = bifurcar.continuation(model, "sigma", min=-1, max=3)
    print(json.dumps({{
        "seconds": stopped,
        "points": [len(b) for b in members],
        "terminations": [b.termination for b in members],
        "monotone": [bool((b["sigma"][1:] > b["sigma"][:-1]).all()) for b in members],
        "again": again.termination,
    }}))
"""


def interrupted_run(how: str, wait: float = 0.5) -> dict:
    """Runs SCRIPT in a new interpreter, sends it SIGINT `wait` seconds into the run and
    returns what it printed about the interrupted run."""
    process = subprocess.Popen(
        [sys.executable, "-c", SCRIPT, how],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        assert process.stdout.readline().strip() == "running"
        time.sleep(wait)
        process.send_signal(signal.SIGINT)
        out, err = process.communicate(timeout=30)
    finally:
        process.kill()
    assert process.returncode == 0, err
    return json.loads(out)


def test_sigint_ends_a_run_at_its_next_point_and_keeps_it():
    done = interrupted_run("forward")
    # The run stops at the next accepted step, not at the end of millions of steps.
    assert done["seconds"] < 5
    assert done["points"][0] > 10 and done["monotone"] == [True]
    assert done["terminations"] == ["interrupted by Ctrl-C"]
    # The request was cleared: the next run goes to its end.
    assert done["again"] == "parameter bound reached (3)"


def test_sigint_during_a_run_both_ways_ends_the_side_that_runs():
    done = interrupted_run("both")
    # The backward side ends at sigma = -1 first; the forward side is the one interrupted.
    (termination,) = done["terminations"]
    assert termination.startswith("interrupted by Ctrl-C (backward: ")
    assert termination.endswith("; forward: interrupted)")


def test_sigint_ends_every_member_of_a_family():
    done = interrupted_run("family")
    assert len(done["points"]) == 2 and min(done["points"]) > 10
    assert done["terminations"] == ["interrupted by Ctrl-C"] * 2


def test_an_uncaught_interrupt_ends_the_script_as_ctrl_c_does():
    process = subprocess.Popen(
        [sys.executable, "-c", f"import bifurcar\nprint('running', flush=True)\n"
         f"bifurcar.continuation(bifurcar.problem('duffing'), 'sigma', {LONG})"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        assert process.stdout.readline().strip() == "running"
        time.sleep(0.3)
        process.send_signal(signal.SIGINT)
        _, err = process.communicate(timeout=30)
    finally:
        process.kill()
    assert process.returncode == 1
    assert err.strip().splitlines()[-1] == "bifurcar.Interrupted: interrupted by Ctrl-C"


def test_a_python_sigint_handler_of_ones_own_ends_the_run_with_its_exception():
    # The handler in force during the run passes SIGINT on to Python's handler, and puts
    # it back afterwards: the next SIGINT goes to the same Python handler.
    script = f"""
import json, os, signal
import bifurcar

def handler(signum, frame):
    raise RuntimeError("own handler")

signal.signal(signal.SIGINT, handler)
print("running", flush=True)
try:
    bifurcar.continuation(bifurcar.problem("duffing"), "sigma", {LONG})
    ran = "to its end"
except RuntimeError as e:
    ran = str(e)
try:
    os.kill(os.getpid(), signal.SIGINT)
    after = "nothing"
except RuntimeError as e:
    after = str(e)
print(json.dumps({{"ran": ran, "after": after, "same": signal.getsignal(signal.SIGINT) is handler}}))
"""
    process = subprocess.Popen(
        [sys.executable, "-c", script],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        assert process.stdout.readline().strip() == "running"
        time.sleep(0.3)
        process.send_signal(signal.SIGINT)
        out, err = process.communicate(timeout=30)
    finally:
        process.kill()
    assert process.returncode == 0, err
    assert json.loads(out) == {"ran": "own handler", "after": "own handler", "same": True}


def test_a_run_from_another_python_thread_gives_the_main_threads_branch():
    import threading

    import bifurcar

    model = bifurcar.problem("duffing")
    found = {}

    def run():
        found["branch"] = bifurcar.continuation(model, "sigma", min=-1, max=3)
        found["family"] = bifurcar.family(model, "sigma", "k", [0.2, 0.3], min=-1, max=3)

    thread = threading.Thread(target=run)
    thread.start()
    thread.join()
    assert found["branch"].to_json() == bifurcar.continuation(model, "sigma", min=-1, max=3).to_json()
    family = bifurcar.family(model, "sigma", "k", [0.2, 0.3], min=-1, max=3)
    assert [b.to_json() for b in found["family"]] == [b.to_json() for b in family]

# Stopping a long run: an exception raised by the progress callback, and a real Ctrl-C (SIGINT).
import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest

import agglofit
from conftest import tiny_scenario


class Stop(Exception):
    pass


def interrupt_child(code, args, env, ready, wait_s, timeout_s):
    """Runs `code` in a fresh interpreter, waits for its first line (`ready`), then `wait_s` more, and
    sends SIGINT. Returns (return code, rest of its output, seconds from the signal to its exit)."""
    p = subprocess.Popen([sys.executable, "-c", code, *args], stdout=subprocess.PIPE, text=True, env=env)
    try:
        assert p.stdout.readline().strip() == ready
        time.sleep(wait_s)
        sent = time.monotonic()
        p.send_signal(signal.SIGINT)
        out, _ = p.communicate(timeout=timeout_s)
        return p.returncode, out, time.monotonic() - sent
    finally:
        if p.poll() is None:
            p.kill()


def test_an_exception_raised_by_the_callback_ends_the_run():
    events = []

    def progress(e):
        events.append(e)
        if e["event"] == "stage" and e["stage"] == "compaction":
            raise Stop("enough")

    with pytest.raises(Stop, match="enough"):
        agglofit.run_scenario(tiny_scenario(), progress=progress, progress_seconds=0.0)
    # Nothing was reported after the raise: the run stopped there.
    assert events[-1]["event"] == "stage" and events[-1]["stage"] == "compaction"
    assert [e["stage"] for e in events if e["event"] == "stage_end"] == ["filling"]


def test_keyboard_interrupt_from_the_callback_is_raised_as_is():
    def progress(e):
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        agglofit.run_scenario(tiny_scenario(), progress=progress, progress_seconds=0.0)


def test_ctrl_c_stops_a_run_with_keyboard_interrupt():
    # A run of the default scenario (5,000 particles: minutes) without a callback, sent SIGINT once
    # it has run for a second: it must end within seconds with KeyboardInterrupt. No Python code runs
    # meanwhile, so only the check in the progress path can raise it.
    child = textwrap.dedent("""
        import sys, time, agglofit
        print("started", flush=True)
        start = time.monotonic()
        try:
            agglofit.run_scenario(progress_seconds=0.05)
        except KeyboardInterrupt:
            print(f"KeyboardInterrupt after {time.monotonic() - start:.3f} s", flush=True)
            sys.exit(3)
        print("finished", flush=True)
    """)
    env = dict(os.environ, OMP_NUM_THREADS="1")
    # 1 s in: inside the filling stage.
    code, out, stopped = interrupt_child(child, [], env, "started", 1.0, 30)
    assert code == 3, out
    assert out.startswith("KeyboardInterrupt after")
    assert float(out.split()[2]) >= 0.9  # the signal came during the run (sent 1 s in), not before it
    assert stopped < 10.0


def test_ctrl_c_stops_tablets_prepared_one_per_thread(tmp_path):
    # Two tablets of the default scenario (5,000 particles, stages 1-4: minutes each) prepared one per
    # thread on two threads, which report no progress, sent SIGINT 2 s after the preparation began:
    # KeyboardInterrupt must come within seconds, and the tablet cache must hold no half-written file
    # and no tablet (neither preparation had finished).
    cache = tmp_path / "tablets"
    child = textwrap.dedent("""
        import sys, time, agglofit
        def progress(e):
            if e["event"] == "message" and "one per thread" in e["message"]:
                print("preparing", flush=True)
        start = time.monotonic()
        try:
            agglofit.synthesise(300.0, 30.0, replicates=2, cache=sys.argv[1], progress=progress)
        except KeyboardInterrupt:
            print(f"KeyboardInterrupt after {time.monotonic() - start:.3f} s", flush=True)
            sys.exit(3)
        print("finished", flush=True)
    """)
    env = dict(os.environ, OMP_NUM_THREADS="2")
    code, out, stopped = interrupt_child(child, [str(cache)], env, "preparing", 2.0, 60)
    assert code == 3, out
    assert out.startswith("KeyboardInterrupt after")
    assert stopped < 10.0
    entries = sorted(cache.glob("tablet_*"))
    assert len(entries) == 2  # both preparations had begun
    files = [f for f in cache.rglob("*") if f.is_file()]
    assert not [f for f in files if ".tmp." in f.name], files  # every file was published whole, or not at all
    assert not [f for f in files if f.name in ("4_relaxation.ckpt", "tablet.json")], files

"""Long calls release the GIL (a solve in a thread leaves the interpreter responsive) and Ctrl-C interrupts
them."""

import _thread
import threading
import time
from pathlib import Path

import pytest

import posture_opt as po

LADDER = str(Path(__file__).resolve().parents[2] / "problems/ladder.json")


def test_solve_in_thread_leaves_interpreter_responsive():
    # 120 starts: with the exact gradient an 8-start solve can finish in under 0.3 s.
    pb = po.Problem.load(LADDER, overrides={"optimize.solver.starts": 120})
    result = {}
    t = threading.Thread(target=lambda: result.setdefault("s", pb.solve()))
    t0 = time.perf_counter()
    t.start()
    ticks, worst_gap, last = 0, 0.0, time.perf_counter()
    while t.is_alive():
        time.sleep(0.005)
        now = time.perf_counter()
        worst_gap, last, ticks = max(worst_gap, now - last), now, ticks + 1
    elapsed = time.perf_counter() - t0
    assert elapsed > 0.3, "the solve was too quick to show anything"
    # The main thread kept running every few ms throughout (a held GIL would stall it for the whole solve).
    assert ticks > elapsed / 0.05, (ticks, elapsed)
    assert worst_gap < min(0.5, elapsed / 2), (worst_gap, elapsed)
    assert abs(result["s"].drmsi - pb.solve().drmsi) == 0.0


def test_ctrl_c_interrupts_solve():
    # 400 starts instead of 8: a solve of several seconds (with the exact gradient), so the interrupt lands well
    # inside it even on a loaded machine.
    pb = po.Problem.load(LADDER, overrides={"optimize.solver.starts": 400})
    sent = []

    def ctrl_c():
        sent.append(time.perf_counter())
        _thread.interrupt_main()  # what Ctrl-C does: SIGINT's flag for the main thread

    timer = threading.Timer(0.3, ctrl_c)
    t0 = time.perf_counter()
    timer.start()
    try:
        pb.solve()
        raised = None
        timer.cancel()  # a solve that ended first must not leave an interrupt pending for the test runner
    except KeyboardInterrupt:
        raised = time.perf_counter()
    timer.join()
    assert sent, "the timer never fired"
    assert raised is not None, f"the solve ran to its end ({time.perf_counter() - t0:.2f} s) without the interrupt"
    # Signals are checked every 50 ms while the worker runs.
    assert raised - sent[0] < 0.5, (raised - sent[0])

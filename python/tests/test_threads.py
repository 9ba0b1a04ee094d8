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
    pb = po.Problem.load(LADDER)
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
    pb = po.Problem.load(LADDER)
    t0 = time.perf_counter()
    pb.solve()
    full = time.perf_counter() - t0
    timer = threading.Timer(0.1, _thread.interrupt_main)  # what Ctrl-C does: SIGINT's flag for the main thread
    timer.start()
    t0 = time.perf_counter()
    with pytest.raises(KeyboardInterrupt):
        pb.solve()
    interrupted = time.perf_counter() - t0
    timer.join()
    assert interrupted < 0.1 + 0.2 and interrupted < full, (interrupted, full)

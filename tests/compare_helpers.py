"""Helpers of the planners compare tests: a small dynamic problem and worker task functions."""

from __future__ import annotations

import os
import time
from pathlib import Path

# A small dynamic_navigation: the robot crosses the lane of one human (hand-checked in
# tests/test_simulation.py). The classical plan from every start with the human at an end of
# its lane is moveNorth, moveNorth, and the human, forced back to the middle, walks into it.
CROSSING = """\
# crossing.adl: the robot crosses a row on which a human walks to and fro (a small
# dynamic_navigation for the tests of planners compare).
#
#     y  x: 0 1 2 3 4
#     2     . . G . .      G  goal (2, 2)
#     1     # h h h #      h  the human's lane (x 1..3); # wall
#     0     . . S . .      S  start (2, 0)
domain crossing

var o_x: 1..3
var o_y: 1..1
var a_x: 0..4
var a_y: 0..2

agent robot = (a_x, a_y)
agent human = (o_x, o_y)

Init({a_x = 2, a_y = 0})

Action(moveNorth, SYS, PRECOND: TRUE EFFECT: {a_y = a_y + 1, a_x = a_x})
Action(moveEast, SYS, PRECOND: TRUE EFFECT: {a_x = a_x + 1, a_y = a_y})
Action(moveSouth, SYS, PRECOND: TRUE EFFECT: {a_y = a_y - 1, a_x = a_x})
Action(moveWest, SYS, PRECOND: TRUE EFFECT: {a_x = a_x - 1, a_y = a_y})

Action(walk1, ENV, PRECOND: {o_x = 2} EFFECT: {o_x = 1}, {o_x = 3})
Action(walk2, ENV, PRECOND: {o_x = 1}, {o_x = 3} EFFECT: {o_x = 2})

Guarantee({!(a_x' = 0 & a_y' = 1), !(a_x' = 4 & a_y' = 1)})
Guarantee({!(a_x' = o_x & a_y' = o_y)})
Guarantee({!(a_x' = o_x' & a_y' = o_y')})

Fairness({o_x = 3})

Goal({a_x = 2, a_y = 2})
"""


def write_crossing(folder: Path) -> Path:
    """``crossing.adl`` in ``folder``."""
    path = folder / "crossing.adl"
    path.write_text(CROSSING, encoding="utf-8")
    return path


# --- worker tasks for the runner tests (called as fn(*args, progress=cb)) ---------------------

def double(x: int, progress) -> int:
    """Reports three progress steps and returns 2x."""
    for i in range(3):
        progress(i + 1, 3)
    return 2 * x


def abort(progress) -> None:
    """Dies of SIGABRT."""
    os.abort()


def exit_seven(progress) -> None:
    """Exits with code 7 and no result."""
    os._exit(7)


def sleep_forever(progress) -> None:
    """Never returns."""
    while True:
        time.sleep(0.05)


def allocate_forever(progress) -> None:
    """Allocates until MemoryError."""
    blocks = []
    while True:
        blocks.append(bytearray(32 * 1024 * 1024))


def divide_by_zero(progress) -> float:
    """Raises ZeroDivisionError."""
    return 1 / 0


def unpicklable(progress):
    """Returns a value that cannot travel through a pipe."""
    return lambda: None


def cudd_dies(progress) -> None:
    """Ends as CUDD ends a process that cannot allocate: its message on descriptor 2, then exit status 1."""
    os.write(2, b"CUDD: out of memory allocating 8388608 bytes\n")
    os._exit(1)


def write_to_stderr(progress) -> int:
    """Writes to descriptor 2 as a C library would, then returns."""
    os.write(2, "a line from the worker: é\n".encode())
    return 1


def exit_one(progress) -> None:
    """Exits with status 1 and no result, saying nothing."""
    os._exit(1)


def blas_threads(progress=None):
    """The worker's OPENBLAS_NUM_THREADS."""
    import os

    return os.environ.get("OPENBLAS_NUM_THREADS")


def fork_a_worker(progress=None):
    """A worker that starts a worker of its own (``planners.bounded`` does)."""
    from planners.runner import Task, run_tasks

    return run_tasks([Task("inner", double, (4,))], start_method="fork")["inner"].value

"""Fast Downward as a peer: the driver inside the ``up-fast-downward`` wheel, run and read.

The wheel (a ``peers`` extra) ships the translator and the ``downward`` search binary under
``up_fast_downward/downward``; ``driver()`` finds ``fast-downward.py`` there (``FAST_DOWNWARD``
overrides it). ``run`` calls it on a domain and problem in a scratch folder with a search string
and returns what it printed that we compare: status (from its exit code, ``driver/returncodes.py``:
0 found, 11 proven unsolvable, 12 incomplete, 22 memory, 23 time, 34 unsupported), plan cost,
length, expansions, the initial heuristic value, and its own times.
"""

from __future__ import annotations

import importlib.util
import os
import re
import signal
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

_STATUS = {0: "plan", 11: "no_plan", 12: "unknown", 22: "memout", 23: "timeout", 34: "unsupported"}


@dataclass(frozen=True)
class FDRun:
    """One Fast Downward run."""

    status: str
    seconds: float                      # wall time of the whole driver call
    cost: int | None = None
    length: int | None = None
    expansions: int | None = None
    h_init: int | None = None
    search_seconds: float | None = None
    planner_seconds: float | None = None  # FD's own "Planner time" (translator + search)
    details: dict = field(default_factory=dict)


def driver() -> Path | None:
    """``fast-downward.py`` of the installed ``up_fast_downward`` wheel (or ``$FAST_DOWNWARD``)."""
    env = os.environ.get("FAST_DOWNWARD")
    if env:
        return Path(env)
    spec = importlib.util.find_spec("up_fast_downward")
    if spec is None or not spec.submodule_search_locations:
        return None
    path = Path(list(spec.submodule_search_locations)[0]) / "downward" / "fast-downward.py"
    return path if path.is_file() else None


def _number(pattern: str, text: str, kind=int):
    found = re.findall(pattern, text)
    return kind(found[-1]) if found else None


def _kill_group(proc: subprocess.Popen) -> None:
    """Stop the driver and every process it started, and reap the driver."""
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except ProcessLookupError:
        pass
    proc.communicate()


def run(domain: str | Path, problem: str | Path, search: str = "astar(lmcut())",
        timeout: float = 60.0) -> FDRun:
    """Fast Downward on ``domain``/``problem`` with ``search``, under a wall-clock ``timeout``."""
    path = driver()
    if path is None:
        return FDRun("unsupported", 0.0, details={"reason": "up-fast-downward is not installed"})
    with tempfile.TemporaryDirectory(prefix="fd-") as scratch:
        cmd = [sys.executable, str(path), "--search-time-limit", f"{max(1, int(timeout))}s",
               str(Path(domain).resolve()), str(Path(problem).resolve()), "--search", search]
        t0 = time.perf_counter()
        # The driver starts the translator and the search as children of its own: in a session
        # of their own, so that a driver stopped at the limit takes them with it (no orphan
        # search keeps a core busy for the runs that follow).
        proc = subprocess.Popen(cmd, cwd=scratch, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                text=True, start_new_session=True)
        try:
            stdout, stderr = proc.communicate(timeout=timeout + 30)
        except subprocess.TimeoutExpired:
            _kill_group(proc)
            return FDRun("timeout", time.perf_counter() - t0)
        finally:
            if proc.poll() is None:
                _kill_group(proc)
        seconds = time.perf_counter() - t0
    out = stdout + stderr
    search_code = _number(r"search exit code: (-?\d+)", out)
    code = search_code if search_code is not None else proc.returncode
    return FDRun(_STATUS.get(code, "error"), seconds,
                 cost=_number(r"Plan cost: (\d+)", out), length=_number(r"Plan length: (\d+) step", out),
                 expansions=_number(r"Expanded (\d+) state", out),
                 h_init=_number(r"Initial heuristic value for \w+: (\d+)", out),
                 search_seconds=_number(r"Search time: ([\d.]+)s", out, float),
                 planner_seconds=_number(r"Planner time: ([\d.]+)s", out, float),
                 details={"exit_code": code,
                          "until_last_jump": _number(r"Expanded until last jump: (\d+) state", out)})

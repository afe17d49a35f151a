"""A benchmark's child processes: one command timed (wall around it, CPU of it and the workers it
waited for), optionally with another checkout of the project first on ``PYTHONPATH``.

The A/B benchmarks (``startup``, ``loading``, ``gr1_encode``, ``sat_scale``, ``goap_scale``) run
this checkout and a baseline one process at a time, alternating, from a folder outside both
(the current directory would shadow ``PYTHONPATH``); CPU seconds come from
``getrusage(RUSAGE_CHILDREN)``, so a worker the command waited for counts too.
"""

from __future__ import annotations

import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Sequence, TypeVar

T = TypeVar("T")


@dataclass(frozen=True)
class Timed:
    """One finished child: its output and exit code, wall and CPU seconds."""

    stdout: str
    stderr: str
    returncode: int
    wall: float
    cpu: float


def children_cpu() -> float:
    """CPU seconds (user + system) of every child this process has waited for so far."""
    u = resource.getrusage(resource.RUSAGE_CHILDREN)
    return u.ru_utime + u.ru_stime


def measured(fn: Callable[[], T]) -> tuple[T, float, float]:
    """``fn()``, and the wall seconds around it and the CPU seconds of the children it waited for."""
    cpu, wall = children_cpu(), time.perf_counter()
    value = fn()
    return value, time.perf_counter() - wall, children_cpu() - cpu


def checkout_env(checkout: Path | str | None, **extra: str) -> dict[str, str]:
    """This process's environment with ``checkout`` first on ``PYTHONPATH`` (None: unchanged), and ``extra``."""
    env = dict(os.environ, **extra)
    if checkout is not None:
        env["PYTHONPATH"] = os.pathsep.join([str(checkout), *filter(None, [os.environ.get("PYTHONPATH")])])
    return env


def run_timed(argv: Sequence[str], checkout: Path | str | None = None, timeout: float | None = None,
              cwd: Path | str | None = None, env: dict[str, str] | None = None) -> Timed:
    """Run ``argv`` to its end (from the temporary folder unless ``cwd``; ``checkout`` as
    ``checkout_env``; ``env`` replaces the environment), timed; ``subprocess.TimeoutExpired`` past ``timeout``."""
    done, wall, cpu = measured(lambda: subprocess.run(
        list(argv), env=env if env is not None else checkout_env(checkout), capture_output=True, text=True,
        cwd=str(cwd) if cwd is not None else tempfile.gettempdir(), check=False, timeout=timeout))
    return Timed(done.stdout, done.stderr, done.returncode, wall, cpu)


def run_worker(checkout: Path, script: Path, function: str, *args: Any, timeout: float | None = None) -> Any:
    """``function(*args)`` of ``script`` (a benchmark module's worker) in a fresh interpreter with
    ``checkout`` first on the path, and the JSON it returns; exits with the child's error if it fails."""
    code = (f"import json, runpy, sys; sys.path.insert(0, {str(checkout)!r}); "   # one worker for both
            f"w = runpy.run_path({str(script)!r}, run_name={script.stem + '_worker'!r}); "
            f"print(json.dumps(w[{function!r}](*{list(args)!r})))")
    done = run_timed([sys.executable, "-c", code], checkout, timeout)
    if done.returncode != 0:
        raise SystemExit(f"{checkout}: {script.name} {function}{tuple(args)}: {done.stderr.strip()[-2000:]}")
    return json.loads(done.stdout.strip().splitlines()[-1])

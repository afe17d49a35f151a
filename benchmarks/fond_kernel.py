"""What the FOND engine's FF kernel costs and saves: the one-off price per process, CPU per analysis.

    python -m benchmarks.fond_kernel [DOMAIN/PROBLEM ...]     (default: four suite instances)

A fresh interpreter (as ``planners bench fond`` starts per instance) measures the CPU seconds of
``import numba``, of importing the kernel and of its first call (loading the cached machine
code; compiling it when the cache is empty). Then, per instance of
``../shared/benchmarks/external/fond-suite``, ``Compiled.analyse`` runs on the same states (random
walks from the initial state) in Python and in the kernel, with and without liveness, and the
CPU microseconds per analysis and their ratio are printed, with a check that the answers agree.
Written to ``benchmarks/results/fond_kernel.json``.
"""

from __future__ import annotations

import random
import sys
from pathlib import Path

from benchmarks import kernel_timing

ROOT = Path(__file__).resolve().parents[1]
SUITE = ROOT.parent / "shared" / "benchmarks" / "external" / "fond-suite"
RESULTS = ROOT / "benchmarks" / "results" / "fond_kernel.json"
INSTANCES = ("zenotravel/p06", "first-responders-ipc08/p44", "blocksworld-new/p15", "triangle-tireworld/p20")

PROBE = """
import json, time
c = time.process_time
t = c(); import numba; a = c() - t
t = c(); from planners.backends.gr1.fond import ff_kernel; b = c() - t
from adlne.fond.task import Effect, FondTask, Literals, Operator
from planners.backends.gr1.fond.compiled import Compiled
go = Operator("go", (Literals(),), (Effect(frozenset({0})),))
task = FondTask("probe", ("a",), (go,), frozenset(), (Literals(frozenset({0})),))
t = c(); Compiled(task, kernel="numba").analyse(0); d = c() - t
print(json.dumps({"import_numba": a, "import_kernel": b, "first_call": d}))
"""


def startup() -> dict:
    """CPU seconds of the one-off steps in a fresh interpreter."""
    return kernel_timing.startup(PROBE)


def _states(c, walks: int = 10, steps: int = 30) -> list[int]:
    rng, out = random.Random(1), []
    for _ in range(walks):
        s = c.init
        for _ in range(steps):
            out.append(s)
            ops = c.applicable(s)
            if not ops or c.is_goal(s):
                break
            s = rng.choice(c.outcomes[rng.choice(ops)]).apply(s)
    return out


def per_analysis(name: str) -> dict:
    """Python and kernel CPU microseconds per analysis on one instance's states."""
    from adlne.fond.model import fond_task
    from adlne.pddl import load_pddl
    from planners.backends.gr1.fond.compiled import Compiled

    domain, problem = name.split("/")
    folder = SUITE / domain
    own = folder / f"d{problem[1:]}.pddl"
    model = load_pddl(own if own.is_file() else folder / "domain.pddl", folder / f"{problem}.pddl")
    task = fond_task(model, fair_outcomes=True)
    python, kernel = Compiled(task, kernel="python"), Compiled(task, kernel="numba")
    states = _states(python)
    kernel.analyse(task_init := python.init)   # loads the cached code (its cost is ``startup``'s)
    python.analyse(task_init)
    row: dict = {"instance": name, "atoms": python.n, "units": len(python.unit_pre), "states": len(states)}
    for liveness in (True, False):
        def of(c):
            def fn(s):
                a = c.analyse(s, liveness)
                return a.h, a.helpful, a.live
            return fn
        kernel_timing.python_against_numba(row, "live" if liveness else "plain",
                                           {"python": of(python), "numba": of(kernel)}, states, name)
    return row


def main() -> None:
    kernel_timing.report(PROBE, sys.argv[1:] or list(INSTANCES), per_analysis, "instances", RESULTS)


if __name__ == "__main__":
    main()

"""What the numba kernels of ``goap`` cost and save: the one-off price per process, CPU per evaluation.

    python -m benchmarks.goap_kernels [TASK ...]     (default: four STRIPS tasks)

A fresh interpreter (as ``benchmarks.classical_bench`` starts per task) measures the CPU seconds
of ``import numba``, of importing the kernels and of the first LM-cut call (loading the cached
machine code). Then, per task of ``../shared/benchmarks/external/strips``, LM-cut and h_max run
on the same states (ten random walks of 30 steps from the initial state), in Python and in the
kernels, and the CPU microseconds per evaluation and their ratio are printed, with a check that
the values agree. Written to ``benchmarks/results/goap_kernels.json``.
"""

from __future__ import annotations

import random
import sys
from pathlib import Path

from benchmarks import kernel_timing

ROOT = Path(__file__).resolve().parents[1]
STRIPS = ROOT.parent / "shared" / "benchmarks" / "external" / "strips"
RESULTS = ROOT / "benchmarks" / "results" / "goap_kernels.json"
TASKS = ("elevators/task01", "gripper/task03", "logistics/task04", "satellite/task05")

PROBE = """
import json, time
c = time.process_time
t = c(); import numba; a = c() - t
t = c(); from planners.backends.goap import kernels; b = c() - t
from planners.backends.goap.bitset import BitTask
from planners.backends.goap.heuristics import RelaxedTask
from tests.test_goap import vault_task
bt = BitTask.of(vault_task(3)); flat = kernels.FlatRelaxed.of(RelaxedTask(bt))
t = c(); flat.lmcut(bt.initial); d = c() - t
print(json.dumps({"import_numba": a, "import_kernels": b, "first_call": d}))
"""


def startup() -> dict:
    """CPU seconds of the one-off steps in a fresh interpreter."""
    return kernel_timing.startup(PROBE)


def per_evaluation(name: str) -> dict:
    """Python and kernel CPU microseconds per LM-cut and h_max evaluation on one task's states."""
    from adlne.grounding import ground
    from adlne.pddl import load_pddl
    from planners.backends.goap import heuristics as H
    from planners.backends.goap.bitset import BitTask, SuccessorGenerator

    domain, task = name.split("/")
    bt = BitTask.of(ground(load_pddl(STRIPS / domain / "domain.pddl", STRIPS / domain / f"{task}.pddl"),
                           relevance=True))
    succ, rng, states = SuccessorGenerator(bt), random.Random(1), []
    for _ in range(10):
        s = bt.initial
        for _ in range(30):
            states.append(s)
            ops = succ(s)
            if not ops:
                break
            s = bt.apply(s, rng.choice(ops))
    rt = H.RelaxedTask(bt)
    row: dict = {"task": name, "states": len(states)}
    for label, cls in (("lmcut", H.LMCut), ("hmax", H.HMax)):
        evaluate = {kernel: cls(bt, rt, kernel=kernel) for kernel in ("python", "numba")}
        for h in evaluate.values():
            h(bt.initial)       # the numba one loads its cached code here (its cost is ``startup``'s)
        kernel_timing.python_against_numba(row, label, evaluate, states, name)
    return row


def main() -> None:
    kernel_timing.report(PROBE, sys.argv[1:] or list(TASKS), per_evaluation, "tasks", RESULTS)


if __name__ == "__main__":
    main()

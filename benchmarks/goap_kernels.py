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

import json
import random
import subprocess
import sys
import time
from pathlib import Path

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
    out = subprocess.run([sys.executable, "-c", PROBE], cwd=ROOT, capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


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
        values = {}
        for kernel in ("python", "numba"):
            h = cls(bt, rt, kernel=kernel)
            h(bt.initial)
            t = time.process_time()
            values[kernel] = [h(s) for s in states]
            row[f"{label}_{kernel}_us"] = round((time.process_time() - t) / len(states) * 1e6, 1)
        assert values["python"] == values["numba"], name
        row[f"{label}_speedup"] = round(row[f"{label}_python_us"] / row[f"{label}_numba_us"], 1)
    return row


def main() -> None:
    names = sys.argv[1:] or list(TASKS)
    once = startup()
    print("fresh process, CPU s: " + ", ".join(f"{k} {v:.3f}" for k, v in once.items()), flush=True)
    rows = []
    for name in names:
        rows.append(per_evaluation(name))
        print(rows[-1], flush=True)
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    RESULTS.write_text(json.dumps({"startup": once, "tasks": rows}, indent=1) + "\n", encoding="utf-8")


if __name__ == "__main__":
    main()

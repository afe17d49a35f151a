"""CPU per LM-cut evaluation of this tree's kernel against another tree's, on the same states.

    python -m benchmarks.lmcut_ab --base /tmp/main-copy [--tie 0] [TASK ...]

``--base`` is a source tree (e.g. ``git archive 5dae019 | tar -x -C /tmp/main-copy``) whose
``planners/backends/goap/kernels.py`` is loaded as a module of its own (it imports only numpy and
numba). Per STRIPS task of ``../shared/benchmarks/external/strips`` the states of 40 random walks
of 30 steps from the initial state are evaluated by the base's ``lmcut_value`` (fresh arrays per
call), by ours and by ours in one reused workspace (``lmcut_into``, as the search kernel calls
it); the values must agree, and the best of five passes in CPU microseconds per state is printed
(one process: the machine's load falls on all three alike).
"""

from __future__ import annotations

import argparse
import importlib.util
import random
import sys
import time
from pathlib import Path

from benchmarks.goap_fixed_cost import STRIPS

TASKS = ("elevators/task01", "elevators/task04", "gripper/task04", "logistics/task04")


def _load(path: Path):
    spec = importlib.util.spec_from_file_location("base_kernels", path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module     # (its dataclass looks its module up)
    spec.loader.exec_module(module)
    return module


def _walk_states(bt, succ, walks: int = 40, steps: int = 30) -> list[int]:
    rng, out = random.Random(1), []
    for _ in range(walks):
        s = bt.initial
        for _ in range(steps):
            out.append(s)
            ops = succ(s)
            if not ops:
                break
            s = bt.apply(s, rng.choice(ops))
    return out


def measure(task: str, base, tie: int) -> dict:
    """µs per evaluation of ``task``'s random-walk states: base, ours fresh, ours in a workspace."""
    from adlne.grounding import ground
    from adlne.pddl import load_pddl
    from planners.backends.goap import kernels as K
    from planners.backends.goap.bitset import BitTask, SuccessorGenerator
    from planners.backends.goap.heuristics import RelaxedTask

    domain, name = task.split("/")
    model = load_pddl(STRIPS / domain / "domain.pddl", STRIPS / domain / f"{name}.pddl")
    bt = BitTask.of(ground(model, determinisation="first", relevance=True))
    flat = K.FlatRelaxed.of(RelaxedTask(bt))
    args = (flat.n_atoms, flat.fact_i, flat.fact_g, flat.true_atoms, flat.false_atoms, flat.pre_ptr,
            flat.pre_idx, flat.add_ptr, flat.add_idx, flat.preof_ptr, flat.preof_idx, flat.ach_ptr,
            flat.ach_idx, flat.cost)
    cap = 4 * flat.cap[0]
    ws = K.lmcut_workspace(flat.n_atoms, flat.true_atoms, flat.false_atoms, flat.pre_ptr,
                           flat.add_idx, flat.preof_ptr, cap)
    states = [flat.state(s) for s in _walk_states(bt, SuccessorGenerator(bt))]
    kernels = {"base": lambda st: base.lmcut_value(st, *args, cap, tie),
               "ours": lambda st: K.lmcut_value(st, *args, cap, tie),
               "ours_workspace": lambda st: K.lmcut_into(ws, st, *args, tie)}
    values = {k: [fn(st) for st in states] for k, fn in kernels.items()}
    if not values["base"] == values["ours"] == values["ours_workspace"]:
        raise SystemExit(f"{task}: the kernels disagree")
    best = {k: float("inf") for k in kernels}
    for _ in range(5):
        for k, fn in kernels.items():
            t = time.process_time()
            for st in states:
                fn(st)
            best[k] = min(best[k], (time.process_time() - t) / len(states) * 1e6)
    row = {"task": task, "states": len(states)} | {f"{k}_us": round(v, 1) for k, v in best.items()}
    row["ratio"] = round(best["ours_workspace"] / best["base"], 2)
    return row


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--base", required=True, type=Path)
    ap.add_argument("--tie", type=int, default=0)
    ap.add_argument("tasks", nargs="*", default=list(TASKS))
    args = ap.parse_args()
    if not STRIPS.is_dir():
        raise SystemExit(f"{STRIPS} is missing: the STRIPS tasks are read from ../shared")
    base = _load(args.base / "planners" / "backends" / "goap" / "kernels.py")
    for task in args.tasks:
        print(measure(task, base, args.tie), flush=True)


if __name__ == "__main__":
    main()

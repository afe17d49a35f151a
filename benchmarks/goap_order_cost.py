"""CPU of ``goap`` A* with this tree's code against a baseline tree's, in the same command.

    python -m benchmarks.goap_order_cost --baseline DIR [--runs 5]

``DIR`` holds another checkout of the project (e.g. ``git archive <commit> | tar -x -C DIR``).
Each run is a new interpreter with ``PYTHONPATH`` set to one tree, alternating between the two:
it grounds the task, prepares it as the backend does (``GOAPBackend._prepare``: here Fast
Downward's operator order, its ``BitTask``, successor generator and heuristic; its CPU is
"preparation"), searches once to warm up, then ``REPEAT`` times, and reports the least search
CPU (``time.process_time``), expansions and cost. Cases: blind search on gripper/task03 and
blocks/task05 (the search kernel and the Python loop) and on elevators/task01 (the kernel),
LM-cut on elevators/task01 (the kernel, default tie orders). Medians over ``--runs`` are
printed and written to ``benchmarks/results/goap_order_cost.json``; each tree compiles (or
loads) the kernel once beforehand. Last, the CPU of ``fd_order.in_fd_order`` (this tree, once
per task) on larger tasks.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
STRIPS = ROOT.parent / "shared" / "benchmarks" / "external" / "strips"
RESULTS = ROOT / "benchmarks" / "results" / "goap_order_cost.json"
#: searches per run (the least CPU of them is the run's)
REPEAT = 3
ORDER_TASKS = ("strips/blocks/task05", "strips/elevators/task05", "strips/satellite/task05",
               "ipc-costs/sokoban-opt08-strips/p03", "ipc-costs/pegsol-08-strips/p05")
CASES = (("gripper/task03", "blind", "numba"), ("gripper/task03", "blind", "python"),
         ("blocks/task05", "blind", "numba"), ("blocks/task05", "blind", "python"),
         ("elevators/task01", "blind", "numba"), ("elevators/task01", "lmcut", "numba"))

CHILD = r"""
import json, sys, time
from adlne.grounding import ground
from adlne.pddl import load_pddl
from planners.base import parse_options
from planners.backends.goap import GOAPBackend
from planners.backends.goap.backend import TIES
from planners.backends.goap.search import best_first, kernel_best_first
T = time.process_time
domain, problem, heuristic, kernel, repeat = sys.argv[1:6]
opts = parse_options(GOAPBackend, {"heuristic": heuristic, "kernel": kernel})
model = load_pddl(domain, problem)
task = ground(model, relevance=True)
t = T()
task, bt, succ, h = GOAPBackend._prepare(model, task, opts, {})
prepare = T() - t
if kernel == "numba":
    from planners.backends.goap.search_kernel import KernelSearch
    ks = KernelSearch(bt, heuristic, succ, getattr(h, "rt", None))
    ties = TIES[opts["ties"]] if heuristic == "lmcut" else 0
    run = lambda: kernel_best_first(ks, "astar", ties=ties)
else:
    run = lambda: best_first(bt, h, "astar", 1.0, None, bt.initial, succ)
out = run()
cpu = []
for _ in range(int(repeat)):
    t = T()
    out = run()
    cpu.append(T() - t)
print(json.dumps({"prepare": prepare, "search_cpu": min(cpu), "expansions": out.stats.expansions,
                  "cost": out.cost}))
"""


def child(tree: Path, task: str, heuristic: str, kernel: str) -> dict:
    """One run in a fresh interpreter on ``tree``'s code."""
    folder, name = task.split("/")
    env = {**os.environ, "PYTHONPATH": str(tree)}
    out = subprocess.run([sys.executable, "-c", CHILD, str(STRIPS / folder / "domain.pddl"),
                          str(STRIPS / folder / f"{name}.pddl"), heuristic, kernel, str(REPEAT)],
                         env=env, cwd=tree, capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--baseline", type=Path, required=True)
    ap.add_argument("--runs", type=int, default=5)
    args = ap.parse_args()
    trees = {"this": ROOT, "baseline": args.baseline.resolve()}
    for tree in trees.values():     # compile (or load) each tree's kernel once
        child(tree, "blocks/task01", "lmcut", "numba")
    rows = []
    for task, heuristic, kernel in CASES:
        runs: dict[str, list[dict]] = {k: [] for k in trees}
        for _ in range(args.runs):
            for label, tree in trees.items():
                runs[label].append(child(tree, task, heuristic, kernel))
        row = {"task": task, "heuristic": heuristic, "kernel": kernel}
        for label, got in runs.items():
            row[label] = {"prepare_cpu": statistics.median(r["prepare"] for r in got),
                          "search_cpu": statistics.median(r["search_cpu"] for r in got),
                          "expansions": got[0]["expansions"], "cost": got[0]["cost"]}
            row[label]["us_per_expansion"] = round(1e6 * row[label]["search_cpu"] / row[label]["expansions"], 2)
        a, b = row["this"], row["baseline"]
        rows.append(row)
        print(f"{task} {heuristic} {kernel}: search CPU {a['search_cpu']:.4f} s vs {b['search_cpu']:.4f} s, "
              f"expansions {a['expansions']} vs {b['expansions']}, CPU/expansion {a['us_per_expansion']} vs "
              f"{b['us_per_expansion']} us, cost {a['cost']} vs {b['cost']}, preparation CPU "
              f"{a['prepare_cpu']:.4f} vs {b['prepare_cpu']:.4f} s", flush=True)
    order = {task: order_seconds(task) for task in ORDER_TASKS}
    print("CPU s of fd_order.in_fd_order (once per task):", order)
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    RESULTS.write_text(json.dumps({"cases": rows, "order_seconds": order}, indent=1) + "\n", encoding="utf-8")


def order_seconds(task: str) -> float:
    """CPU seconds of numbering ``task``'s operators in Fast Downward's order (this tree)."""
    import time

    from adlne.grounding import ground
    from adlne.pddl import load_pddl
    from planners.backends.goap.fd_order import in_fd_order

    folder, name = task.rsplit("/", 1)
    base = ROOT.parent / "shared" / "benchmarks" / "external" / folder
    model = load_pddl(base / "domain.pddl", base / f"{name}.pddl")
    grounded = ground(model, relevance=True)
    t = time.process_time()
    in_fd_order(grounded, model)
    return round(time.process_time() - t, 4)


if __name__ == "__main__":
    main()

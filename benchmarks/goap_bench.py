"""Speed of the ``goap`` backend's A*, side by side with pyperplan's A* on the same tasks.

Families: the vault (examples/vault.adl, N = 5..12, unit cost), the static navigation grid
(unit cost for the comparison; with the thesis's wall and lane penalties for our numbers
alone), seeded random STRIPS tasks, and the IPC STRIPS tasks of
``../shared/benchmarks/external/strips`` (parsed and grounded by pyperplan, so both planners
search pyperplan's own task). For each task and heuristic both planners run A* with the same
heuristic under the same time budget; pyperplan runs in a fresh interpreter with
``PYTHONHASHSEED=0``. Printed: expansions, expansions per second and their ratios (ours over
pyperplan's); written: ``benchmarks/results/goap.json``.

    python -m benchmarks.goap_bench [--quick] [--timeout SECONDS]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import subprocess
import sys
import time
from dataclasses import replace
from pathlib import Path
from typing import Any, Iterator

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from adlne.grounding.task import GroundTask  # noqa: E402
from benchmarks import goap_tasks  # noqa: E402
from planners.backends.goap import heuristics as H  # noqa: E402
from planners.backends.goap.bitset import BitTask  # noqa: E402
from planners.backends.goap.search import best_first  # noqa: E402

STRIPS = ROOT.parent / "shared" / "benchmarks" / "external" / "strips"
RESULTS = ROOT / "benchmarks" / "results" / "goap.json"
WORKER = ROOT / "benchmarks" / "goap_pyperplan.py"
MIN_SECONDS = 0.05  # rows where pyperplan searched for less are too short to time


def _ground_example(path: Path, defines: dict[str, int], costs: bool = True) -> GroundTask | None:
    """The grounded example file, or None while it, the loader or the grounder is missing."""
    try:
        from adlne.grounding import ground
        from adlne.load import load_file
    except ImportError:
        return None
    if not path.is_file():
        return None
    return ground(load_file(path, defines), costs=costs)


def navigation_task(penalties: bool) -> GroundTask | None:
    """examples/dynamic_navigation.adl read classically (the humans frozen), with or without
    its Penalty lines."""
    task = _ground_example(ROOT / "examples" / "dynamic_navigation.adl", {}, costs=penalties)
    if task is None:
        return None
    return replace(task, name="navigation+penalties" if penalties else "navigation")


def vault_tasks(sizes: range) -> Iterator[GroundTask]:
    """The vault with N cabinets (the example file when it loads, else the hand-made task)."""
    for n in sizes:
        task = _ground_example(ROOT / "examples" / "vault.adl", {"N": n}) or goap_tasks.vault(n)
        yield replace(task, name=f"vault N={n}")


def random_tasks(count: int) -> Iterator[GroundTask]:
    """Seeded random unit-cost tasks that have a plan (checked by A* with LM-cut)."""
    seed = found = 0
    while found < count:
        task = goap_tasks.random_task(seed, n_atoms=18, n_ops=60, n_goals=5)
        bt = BitTask.of(task)
        out = best_first(bt, H.make("lmcut", bt), deadline=time.perf_counter() + 5)
        if out.status == "plan" and len(out.ops or ()) >= 4:
            found += 1
            yield task
        seed += 1


def ipc_tasks(quick: bool) -> Iterator[GroundTask]:
    """The IPC STRIPS tasks, grounded by pyperplan (skipped when the folder is missing)."""
    if not STRIPS.is_dir():
        return
    from pyperplan.planner import _ground, _parse

    for domain in sorted(p for p in STRIPS.iterdir() if p.is_dir()):
        problems = sorted(domain.glob("task*.pddl"))[: 2 if quick else None]
        for problem in problems:
            task = _ground(_parse(str(domain / "domain.pddl"), str(problem)))
            yield goap_tasks.from_pyperplan(task, f"{domain.name}/{problem.stem}")


def run_ours(task: GroundTask, heuristic: str, timeout: float) -> dict[str, Any]:
    """Our A* on ``task``: status, cost, counters and search seconds."""
    bt = BitTask.of(task)
    h = H.make(heuristic, bt)
    out = best_first(bt, h, deadline=time.perf_counter() + timeout)
    st = out.stats
    return {"status": out.status, "cost": out.cost, "length": None if out.ops is None else len(out.ops),
            "expansions": st.expansions, "evaluated": st.evaluated, "seconds": st.seconds,
            "h_init": st.h_init}


def run_pyperplan(task: GroundTask, heuristic: str, timeout: float) -> dict[str, Any]:
    """pyperplan's A* on the same task, in a fresh interpreter."""
    request = json.dumps({"task": goap_tasks.to_json(task), "heuristic": heuristic, "timeout": timeout})
    env = {**os.environ, "PYTHONHASHSEED": "0"}
    try:
        proc = subprocess.run([sys.executable, str(WORKER)], input=request, capture_output=True,
                              text=True, env=env, timeout=timeout + 120, check=True)
    except (subprocess.TimeoutExpired, subprocess.CalledProcessError) as exc:
        return {"status": "error", "reason": str(exc)[:200]}
    return json.loads(proc.stdout)


def _rate(r: dict[str, Any]) -> float | None:
    secs = r.get("seconds") or 0
    return r["expansions"] / secs if secs > 0 and r.get("expansions") else None


def compare(family: str, task: GroundTask, heuristic: str, timeout: float) -> dict[str, Any]:
    """One row: both planners on one task with one heuristic."""
    ours = run_ours(task, heuristic, timeout)
    peer = run_pyperplan(task, heuristic, timeout)
    row: dict[str, Any] = {"family": family, "task": task.name, "heuristic": heuristic,
                           "atoms": len(task.atoms), "operators": len(task.operators),
                           "ours": ours, "pyperplan": peer}
    ro, rp = _rate(ours), _rate(peer)
    row["ours"]["expansions_per_second"] = ro
    row["pyperplan"]["expansions_per_second"] = rp
    row["speed_ratio"] = ro / rp if ro and rp else None
    both = ours["status"] == "plan" and peer.get("status") == "plan"
    row["expansion_ratio"] = ours["expansions"] / peer["expansions"] if both and peer["expansions"] else None
    if both:
        row["same_length"] = ours["length"] == peer["length"]
    return row


def penalty_rows(quick: bool, timeout: float) -> list[dict[str, Any]]:
    """Ours only: the grids with the thesis's penalties (pyperplan has no action costs)."""
    tasks = [(goap_tasks.static_grid(penalties=True), ("lmcut", "hmax", "blind"))]
    nav = navigation_task(penalties=True)
    if nav is not None:
        tasks.append((nav, ("hmax",) if quick else ("hmax", "lmcut")))
    rows = []
    for task, heuristics in tasks:
        for heuristic in heuristics:
            ours = run_ours(task, heuristic, timeout)
            ours["expansions_per_second"] = _rate(ours)
            rows.append({"family": "penalties", "task": task.name, "heuristic": heuristic,
                         "atoms": len(task.atoms), "operators": len(task.operators), "ours": ours})
    return rows


def _fmt(x: float | None, spec: str = ".0f") -> str:
    return "-" if x is None else format(x, spec)


def _print_row(row: dict[str, Any]) -> None:
    o, p = row["ours"], row.get("pyperplan", {})
    print(f"{row['family']:<15} {row['task']:<22} {row['heuristic']:<6} "
          f"{o['status']:<7} {_fmt(o.get('cost'), 'd') if o.get('cost') is not None else '-':>5} "
          f"{o['expansions']:>8} {_fmt(o['expansions_per_second']):>9} | "
          f"{p.get('status', ''):<7} {p.get('length') if p.get('length') is not None else '-':>5} "
          f"{p.get('expansions', '-'):>8} {_fmt(p.get('expansions_per_second')):>9} | "
          f"{_fmt(row.get('speed_ratio'), '.1f'):>6} {_fmt(row.get('expansion_ratio'), '.2f'):>6}",
          flush=True)


def _geomean(xs: list[float]) -> float | None:
    return math.exp(sum(math.log(x) for x in xs) / len(xs)) if xs else None


def summary(rows: list[dict[str, Any]]) -> dict[str, Any]:
    """Per heuristic: geometric mean of the speed ratios, and expansions on tasks both solved."""
    out: dict[str, Any] = {}
    for h in sorted({r["heuristic"] for r in rows if "pyperplan" in r}):
        rs = [r for r in rows if r["heuristic"] == h and "pyperplan" in r]
        timed = [r for r in rs if r.get("speed_ratio") and r["pyperplan"]["seconds"] >= MIN_SECONDS]
        speed = [r["speed_ratio"] for r in timed]
        both = [r for r in rs if r.get("expansion_ratio") is not None]
        out[h] = {
            "rows": len(rs),
            "speed_ratio_geomean": _geomean(speed),
            "speed_ratio_min": min(speed) if speed else None,
            "timed_rows": len(timed),
            "rows_at_least_3x": sum(x >= 3 for x in speed),
            "both_solved": len(both),
            "expansions_ours": sum(r["ours"]["expansions"] for r in both),
            "expansions_pyperplan": sum(r["pyperplan"]["expansions"] for r in both),
            "fewer_or_equal_expansions": sum(r["expansion_ratio"] <= 1 for r in both),
            "solved_ours": sum(r["ours"]["status"] == "plan" for r in rs),
            "solved_pyperplan": sum(r["pyperplan"].get("status") == "plan" for r in rs),
        }
    return out


def main(argv: list[str] | None = None) -> dict[str, Any]:
    """Run the benchmark, print the table and write the JSON file."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer and smaller tasks")
    ap.add_argument("--timeout", type=float, default=None, help="seconds per planner and task")
    args = ap.parse_args(argv)
    timeout = args.timeout or (10.0 if args.quick else 30.0)
    plan: list[tuple[str, GroundTask, tuple[str, ...]]] = []
    for task in vault_tasks(range(5, 9) if args.quick else range(5, 13)):
        n = int(task.name.split("=")[1])
        plan.append(("vault", task, ("lmcut", "hff") + (("hmax",) if n <= 8 else ())))
    nav = navigation_task(penalties=False)
    if nav is not None:
        plan.append(("navigation", nav, ("hmax",) if args.quick else ("hmax", "lmcut", "hff")))
    plan.append(("grid", goap_tasks.static_grid(), ("lmcut", "hmax", "hff")))
    for task in random_tasks(2 if args.quick else 5):
        plan.append(("random", task, ("lmcut", "hmax", "hff")))
    for task in ipc_tasks(args.quick):
        plan.append(("ipc", task, ("lmcut", "hff") + (("hmax",) if task.name.endswith(("01", "02")) else ())))

    print(f"{'family':<15} {'task':<22} {'h':<6} {'ours':<7} {'cost':>5} {'exp':>8} {'exp/s':>9} | "
          f"{'pyperpl':<7} {'len':>5} {'exp':>8} {'exp/s':>9} | {'speed':>6} {'exp':>6}")
    rows = []
    for family, task, hs in plan:
        for h in hs:
            row = compare(family, task, h, timeout)
            rows.append(row)
            _print_row(row)
    for row in penalty_rows(args.quick, timeout):
        rows.append(row)
        _print_row(row)
    summ = summary(rows)
    print()
    for h, s in summ.items():
        print(f"{h:<6} speed ratio (ours/pyperplan expansions per second, {s['timed_rows']} rows where "
              f"pyperplan searched >= {MIN_SECONDS} s): geomean {_fmt(s['speed_ratio_geomean'], '.1f')}x, "
              f"min {_fmt(s['speed_ratio_min'], '.1f')}x, {s['rows_at_least_3x']} rows >= 3x; "
              f"expansions on the {s['both_solved']} tasks both solved: {s['expansions_ours']} vs "
              f"{s['expansions_pyperplan']} ({s['fewer_or_equal_expansions']} with fewer or equal); "
              f"solved {s['solved_ours']} vs {s['solved_pyperplan']} of {s['rows']}")
    result = {"benchmark": "goap", "quick": args.quick, "timeout": timeout,
              "python": platform.python_version(), "machine": platform.machine(),
              "date": time.strftime("%Y-%m-%d %H:%M:%S"), "summary": summ, "rows": rows}
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    RESULTS.write_text(json.dumps(result, indent=1, default=str))
    print(f"\nwritten {RESULTS.relative_to(ROOT)}")
    return result


if __name__ == "__main__":
    main()

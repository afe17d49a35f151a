"""Classical planning side by side: goap, sat, Fast Downward and pyperplan on STRIPS and ipc-costs.

    python -m benchmarks.classical_bench [--quick] [--timeout S] [--planners goap,sat,fd,pyperplan]
                                        [--sets strips,ipc-costs]   (also: --planners symbolic,fd)
                                        [--skip REGEX]  (tasks whose name matches are left out)
    python -m benchmarks.classical_bench --planners goap,goap@/tmp/main-copy,fd --sets strips

A planner ``NAME@DIR`` is our backend ``NAME`` run from the source tree ``DIR`` (a copy of
another commit, e.g. ``git archive main | tar -x -C DIR``) with this interpreter, so a change is
measured against its baseline in the same command, task by task, under the same load.

Every planner runs on every task in its own process, one at a time, under the same wall-clock
limit, in an order rotated by one from task to task (``run_order``: the first process on a task
took about 0.02 s more CPU on small tasks, round 9, which made the planner named first look
slower); CPU seconds are the child's (``resource.getrusage(RUSAGE_CHILDREN)``, which includes Fast
Downward's translator and search processes). Fast Downward runs ``astar(lmcut())`` from the
``up-fast-downward`` wheel (``benchmarks.fast_downward``), or the search of ``labels.csv`` where
LM-cut refuses the task (conditional effects, axioms); pyperplan runs A* with LM-cut on the
PDDL files (it cannot read action costs or ADL: ``unsupported`` there); ours get the PDDL files
too, so loading and grounding count. Printed and written to ``benchmarks/results/classical.md``
(and ``.json``): per set, each planner's coverage, how many plans have the optimal cost (the
cost of ``labels.csv``, or the shortest length of the STRIPS README), and on the tasks that both
it and Fast Downward solve, the total CPU seconds and the ratio to Fast Downward's (above 1:
slower), with the geometric mean of the per-task ratios.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import re
import resource
import subprocess
import sys
import time
from datetime import datetime, timezone
from pathlib import Path
from typing import Iterator

from . import fast_downward

ROOT = Path(__file__).resolve().parents[1]
EXTERNAL = ROOT.parent / "shared" / "benchmarks" / "external"
RESULTS = ROOT / "benchmarks" / "results"
PLANNERS = ("goap", "sat", "fd", "pyperplan")


def tasks(quick: bool) -> Iterator[dict]:
    """``{set, name, domain, problem, optimum, fd_search}`` for every task."""
    strips = EXTERNAL / "strips"
    readme = (strips / "README.md").read_text(encoding="utf-8") if (strips / "README.md").is_file() else ""
    optimum = {n: int(k) for n, k in re.findall(r"^\| (\w+/task\d+) \| (\d+) \|", readme, re.M)}
    for d in sorted(strips.iterdir()) if strips.is_dir() else ():
        for p in sorted(d.glob("task*.pddl")) if d.is_dir() else ():
            if quick and p.stem > "task02":
                continue
            name = f"{d.name}/{p.stem}"
            yield {"set": "strips", "name": name, "domain": d / "domain.pddl", "problem": p,
                   "optimum": optimum.get(name), "fd_search": "astar(lmcut())"}
    labels = EXTERNAL / "ipc-costs" / "labels.csv"
    rows = list(csv.DictReader(labels.open(encoding="utf-8"))) if labels.is_file() else []
    seen: dict[str, int] = {}
    for row in rows:
        seen[row["domain"]] = seen.get(row["domain"], 0) + 1
        if quick and seen[row["domain"]] > 1:
            continue
        search = row["search"] if "lmcut" not in row["search"] else "astar(lmcut())"
        yield {"set": "ipc-costs", "name": row["problem"][:-5], "domain": EXTERNAL / "ipc-costs" / row["domain_file"],
               "problem": EXTERNAL / "ipc-costs" / row["problem"],
               "optimum": int(row["cost"]) if row["cost"] else None, "fd_search": search}


def _child_cpu() -> float:
    u = resource.getrusage(resource.RUSAGE_CHILDREN)
    return u.ru_utime + u.ru_stime


def run_order(planners: list[str], index: int) -> list[str]:
    """The order the planners run in on the ``index``-th task: rotated by one per task, so that
    none is always first."""
    k = index % len(planners) if planners else 0
    return planners[k:] + planners[:k]


def run_one(planner: str, task: dict, timeout: float) -> dict:
    """One planner on one task: status, cost, length, CPU and wall seconds."""
    before = _child_cpu()
    t0 = time.perf_counter()
    if planner == "fd":
        r = fast_downward.run(task["domain"], task["problem"], task["fd_search"], timeout)
        out = {"status": r.status, "cost": r.cost, "length": r.length, "expansions": r.expansions}
    else:
        backend, _, tree = planner.partition("@")
        cmd = [sys.executable, "-m", "benchmarks.classical_worker", backend, str(task["domain"]),
               str(task["problem"]), str(timeout)]
        env = dict(os.environ, PYTHONHASHSEED="0")
        if tree:    # ahead of the editable install of this tree on sys.path
            env["PYTHONPATH"] = os.pathsep.join([tree, *filter(None, [env.get("PYTHONPATH")])])
        try:
            proc = subprocess.run(cmd, cwd=tree or ROOT, capture_output=True, text=True,
                                  timeout=timeout + 20, env=env)
            lines = [x for x in proc.stdout.splitlines() if x.startswith("{")]
            out = json.loads(lines[-1]) if lines else {"status": "error", "reason": proc.stderr[-300:]}
        except subprocess.TimeoutExpired:
            out = {"status": "timeout"}
    out["wall"] = time.perf_counter() - t0
    out["cpu"] = _child_cpu() - before
    if out["status"] == "plan" and out["wall"] > timeout:
        out["status"] = "timeout"   # answered, but past the limit
    return out


def summarise(rows: list[dict], planners: list[str]) -> list[dict]:
    """Per set and planner: coverage, optimal costs, CPU against Fast Downward."""
    out = []
    for kind in ("strips", "ipc-costs"):
        mine = [r for r in rows if r["set"] == kind]
        if not mine:
            continue
        for p in planners:
            solved = [r for r in mine if r[p]["status"] == "plan"]
            optimal = [r for r in solved if r["optimum"] is not None and r[p]["cost"] == r["optimum"]]
            common = [r for r in solved if r.get("fd", {}).get("status") == "plan"]
            cpu = sum(r[p]["cpu"] for r in common)
            fd_cpu = sum(r["fd"]["cpu"] for r in common)
            ratios = [r[p]["cpu"] / r["fd"]["cpu"] for r in common if r["fd"]["cpu"] > 0 and r[p]["cpu"] > 0]
            out.append({"set": kind, "planner": p, "tasks": len(mine), "solved": len(solved),
                        "optimal_cost": len(optimal), "common_with_fd": len(common), "cpu": round(cpu, 2),
                        "fd_cpu": round(fd_cpu, 2), "ratio": round(cpu / fd_cpu, 2) if fd_cpu else None,
                        "geomean": round(math.exp(sum(map(math.log, ratios)) / len(ratios)), 2) if ratios else None})
    return out


def markdown(summary: list[dict], timeout: float, command: str) -> str:
    """The README table."""
    lines = [f"`{command}` ({timeout:g} s per task, one run at a time, "
             f"{datetime.now(timezone.utc).strftime('%Y-%m-%d')}):", "",
             "| set | planner | solved | optimal cost | common with FD | CPU s | FD CPU s | ratio | geomean |",
             "|---|---|---:|---:|---:|---:|---:|---:|---:|"]
    for s in summary:
        lines.append(f"| {s['set']} | {s['planner']} | {s['solved']}/{s['tasks']} | {s['optimal_cost']} | "
                     f"{s['common_with_fd']} | {s['cpu']} | {s['fd_cpu']} | {s['ratio'] if s['ratio'] is not None else '-'}"
                     f" | {s['geomean'] if s['geomean'] is not None else '-'} |")
    return "\n".join(lines) + "\n"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="two STRIPS tasks per domain, one ipc-costs task per domain")
    ap.add_argument("--timeout", type=float, default=60.0)
    ap.add_argument("--planners", default=",".join(PLANNERS))
    ap.add_argument("--out", default=str(RESULTS / "classical"))
    ap.add_argument("--sets", default="strips,ipc-costs", help="strips, ipc-costs or both")
    ap.add_argument("--skip", default="", help="leave out the tasks whose name matches this regex")
    args = ap.parse_args()
    planners = [p.strip() for p in args.planners.split(",") if p.strip()]
    rows = []
    sets = [x.strip() for x in args.sets.split(",") if x.strip()]
    for task in tasks(args.quick):
        if task["set"] not in sets or (args.skip and re.search(args.skip, task["name"])):
            continue
        row = {k: (str(v) if isinstance(v, Path) else v) for k, v in task.items()}
        ran = {}
        for p in run_order(planners, len(rows)):
            if p == "pyperplan" and task["set"] == "ipc-costs" and "psr-small" not in task["name"]:
                ran[p] = {"status": "unsupported", "cpu": 0.0, "wall": 0.0,
                          "reason": "pyperplan reads STRIPS without action costs"}
                continue
            ran[p] = run_one(p, task, args.timeout)
        row.update((p, ran[p]) for p in planners)
        rows.append(row)
        print(task["set"], task["name"], " ".join(f"{p}={row[p]['status']}:{row[p].get('cost')}:{row[p]['cpu']:.2f}s"
                                                 for p in planners), flush=True)
    summary = summarise(rows, planners)
    command = "python -m benchmarks.classical_bench" + (" --quick" if args.quick else "") + \
        (f" --timeout {args.timeout:g}" if args.timeout != 60 else "") + \
        (f" --planners {','.join(planners)}" if planners != list(PLANNERS) else "") + \
        (f" --sets {','.join(sets)}" if sets != ["strips", "ipc-costs"] else "") + \
        (f" --skip '{args.skip}'" if args.skip else "") + \
        (f" --out {os.path.relpath(Path(args.out).resolve(), ROOT)}"
         if Path(args.out).resolve() != (RESULTS / "classical").resolve() else "")
    text = markdown(summary, args.timeout, command)
    print(text)
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out + ".md").write_text(text, encoding="utf-8")
    Path(args.out + ".json").write_text(json.dumps({"rows": rows, "summary": summary, "timeout": args.timeout},
                                                   indent=1, default=str) + "\n", encoding="utf-8")


if __name__ == "__main__":
    main()

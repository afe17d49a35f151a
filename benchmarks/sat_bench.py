"""Speed of the ``sat`` backend: time to the proven-optimal plan, against peers in the same run.

    python -m benchmarks.sat_bench [--quick] [--timeout SECONDS] [--ablation] [--out FILE]
    python -m benchmarks.sat_bench --strips [KEY=VALUE ...] [--timeout SECONDS] [--out FILE]

Problems: the vault of thesis 4.1 with N = 5, 10, 20, 30 cabinets (optimal plans of 2N + 3
steps), the static (classical) reading of the dynamic-navigation grid of thesis 4.2, and seeded
random deterministic problems. Solvers: ``sat`` (SAT, the default options), ``sat`` with
``encoding=smt``, the A* backend ``goap`` (LM-cut, optimal), and pyperplan (A* with LM-cut) on
the STRIPS export of the grounded task (``adlne.grounding.pddl``). ``--ablation`` adds SAT
without landmarks and counter abstraction, ∀-step and ∃-step (satisficing) plans, and the
adjacent-order redundancy clauses. Ratios are each solver's seconds over SAT's.
Results go to ``benchmarks/results/sat.json``. ``--strips`` runs ``sat`` with the given options
on every STRIPS task of the shared set instead, each in a child process (``classical_worker``,
CPU seconds from the child's resource usage) and counts the plans and those of optimal length.
"""

from __future__ import annotations

import argparse
import json
import platform
import tempfile
import time
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

from adlne.grounding.ground import ground
from adlne.grounding.pddl import to_pddl
from planners.base import solve

from planners.testing import families as F
from .peers import available, run_peer

RESULTS = Path(__file__).resolve().parent / "results"


def problems(quick: bool) -> list[F.Problem]:
    """The benchmark problems (``quick``: smaller sizes)."""
    sizes = (5, 10) if quick else (5, 10, 20, 30)
    out = [F.vault(n) for n in sizes]
    out.append(F.dynamic_navigation())
    for size in ((4, 8) if quick else (8, 12, 16, 20, 24)):
        out += [F.random_deterministic(size, seed) for seed in range(2 if quick else 3)]
    return out


def solvers(ablation: bool) -> list[tuple[str, str, dict[str, str]]]:
    """(label, backend, options) of every solver; the first is the reference of the ratios."""
    out = [("sat", "sat", {}), ("smt", "sat", {"encoding": "smt"}), ("goap", "goap", {})]
    if ablation:
        out.insert(1, ("sat-plain", "sat", {"landmarks": "false", "abstraction": "false"}))
        out.insert(2, ("sat-parallel", "sat", {"steps": "parallel"}))
        out.insert(3, ("sat-exists", "sat", {"steps": "exists"}))
        out.insert(4, ("sat-order", "sat", {"order": "adjacent"}))
    return out


def _backend(name: str) -> Any:
    if name == "sat":
        from planners.backends.sat import SATBackend
        return SATBackend()
    try:
        from planners.backends.goap import GOAPBackend
    except ImportError:
        return None
    return GOAPBackend()


def run_backend(label: str, name: str, options: dict[str, str], problem: F.Problem,
                timeout: float) -> dict[str, Any]:
    """One backend run as a record."""
    backend = _backend(name)
    if backend is None:
        return {"solver": label, "status": "unsupported", "reason": f"backend {name} is not installed"}
    model = problem.load()
    start = time.perf_counter()
    r = solve(backend, model, options, deadline=timeout)
    seconds = time.perf_counter() - start
    rec: dict[str, Any] = {"solver": label, "status": r.status.value, "length": r.length, "cost": r.cost,
                           "seconds": round(seconds, 4)}
    for key in ("horizon", "lower_bound", "variables", "clauses", "assertions", "seconds", "reason"):
        if key in r.details:
            rec["phases" if key == "seconds" else key] = r.details[key]
    return rec


def run_pyperplan(problem: F.Problem, timeout: float) -> dict[str, Any]:
    """pyperplan (A* with LM-cut) on the STRIPS export of the grounded task."""
    why = available("pyperplan")
    if why:
        return {"solver": "pyperplan", "status": "unsupported", "reason": why}
    model = problem.load()
    start = time.perf_counter()
    task = ground(model, costs=False)
    domain, prob = to_pddl(task)
    with tempfile.TemporaryDirectory(prefix="sat-bench-") as tmp:
        d, p = Path(tmp, "domain.pddl"), Path(tmp, "problem.pddl")
        d.write_text(domain, encoding="utf-8")
        p.write_text(prob, encoding="utf-8")
        export = time.perf_counter() - start
        run = run_peer("pyperplan", None, (str(d), str(p)), timeout)
    return {"solver": "pyperplan", "status": run.status, "length": run.length,
            "seconds": round(run.seconds + export, 4), "search_seconds": round(run.seconds, 4),
            "operators": len(task.operators), **({"reason": run.reason} if run.reason else {})}


def strips(options: list[str], timeout: float, out: Path) -> int:
    """``sat`` with ``options`` on every STRIPS task: status, length against the optimum, CPU."""
    import resource
    import subprocess
    import sys

    from .classical_bench import ROOT, tasks

    rows = []
    for task in tasks(False):
        if task["set"] != "strips":
            continue
        u0 = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        cmd = [sys.executable, "-m", "benchmarks.classical_worker", "sat", str(task["domain"]),
               str(task["problem"]), str(timeout), *options]
        try:
            proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=timeout + 20)
            lines = [x for x in proc.stdout.splitlines() if x.startswith("{")]
            rec = json.loads(lines[-1]) if lines else {"status": "error", "reason": proc.stderr[-300:]}
        except subprocess.TimeoutExpired:
            rec = {"status": "timeout"}
        u1 = resource.getrusage(resource.RUSAGE_CHILDREN)
        rec.update(name=task["name"], optimum=task["optimum"], wall=round(time.perf_counter() - t0, 2),
                   cpu=round(u1.ru_utime + u1.ru_stime - u0.ru_utime - u0.ru_stime, 2))
        if rec["status"] == "plan" and rec["wall"] > timeout:
            rec["status"] = "timeout"   # answered, but past the limit
        rows.append(rec)
        print(f"{task['name']:20} {rec['status']:8} {str(rec.get('length')):>5} {str(task['optimum']):>5} "
              f"{rec['cpu']:7.2f} s CPU {rec['wall']:7.2f} s wall", flush=True)
    solved = [r for r in rows if r["status"] == "plan"]
    summary = {"options": options, "tasks": len(rows), "solved": len(solved),
               "optimal_length": sum(r.get("length") == r["optimum"] for r in solved),
               "cpu_solved": round(sum(r["cpu"] for r in solved), 2)}
    print(json.dumps(summary))
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps({"format": "planners-sat-strips/1", "timeout": timeout,
                               "date": datetime.now(timezone.utc).isoformat(timespec="seconds"),
                               "summary": summary, "rows": rows}, indent=1), encoding="utf-8")
    print(f"results: {out}")
    return 0


def main(argv: list[str] | None = None) -> int:
    """Run the campaign, print a table with ratios, write the JSON results."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="smaller sizes")
    ap.add_argument("--timeout", type=float, default=60.0, help="seconds per run (default 60)")
    ap.add_argument("--ablation", action="store_true",
                    help="also SAT without landmarks and abstraction, and ∀-step SAT")
    ap.add_argument("--out", type=Path, default=None)
    ap.add_argument("--strips", nargs="*", metavar="KEY=VALUE", default=None,
                    help="run sat with these options on the STRIPS tasks instead")
    args = ap.parse_args(argv)
    if args.strips is not None:
        return strips(args.strips, args.timeout, args.out or RESULTS / "sat-strips.json")
    args.out = args.out or RESULTS / "sat.json"
    rows = []
    labels = [s[0] for s in solvers(args.ablation)] + ["pyperplan"]
    print(f"{'problem':24} " + " ".join(f"{x:>14}" for x in labels))
    for problem in problems(args.quick):
        records = [run_backend(label, name, opts, problem, args.timeout)
                   for label, name, opts in solvers(args.ablation)]
        records.append(run_pyperplan(problem, args.timeout))
        ref = records[0]
        for rec in records:
            if rec.get("status") in ("plan", "no_plan") and ref.get("status") in ("plan", "no_plan") \
                    and ref["seconds"] > 0:
                rec["ratio_to_sat"] = round(rec["seconds"] / ref["seconds"], 2)
        # sequential optimal solvers agree on the length (goap minimises cost, ∀-step parallel steps,
        # ∃-step is satisficing)
        lengths = {r["length"] for r in records
                   if r.get("status") == "plan" and r["solver"] not in ("goap", "sat-parallel", "sat-exists")}
        row = {"problem": problem.name, "family": problem.family, "size": problem.size,
               "agree": len(lengths) <= 1, "runs": records}
        rows.append(row)
        cells = []
        for rec in records:
            if rec.get("status") in ("plan", "no_plan"):
                text = f"{rec['seconds']:.3f}s"
                if "ratio_to_sat" in rec and rec is not ref:
                    text += f" x{rec['ratio_to_sat']}"
            else:
                text = rec.get("status", "?")
            cells.append(f"{text:>14}")
        length = ref.get("length")
        print(f"{problem.name[:18]:18} {str(length):>5} " + " ".join(cells)
              + ("" if row["agree"] else "  DISAGREE"), flush=True)
    out = {"format": "planners-sat-bench/1",
           "date": datetime.now(timezone.utc).isoformat(timespec="seconds"),
           "machine": {"python": platform.python_version(), "platform": platform.platform()},
           "timeout": args.timeout, "rows": rows}
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(out, indent=1), encoding="utf-8")
    print(f"results: {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

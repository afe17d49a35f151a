"""Mutex groups and finite-domain variables against Fast Downward's translator, task by task.

    python -m benchmarks.invariants_bench [--out benchmarks/results/invariants.json] [--only SUBSTR]

For every task of ``benchmarks.lmcut_fd.tasks`` (the STRIPS tasks and the ipc-costs tasks
without conditional effects): the seconds of ``adlne.grounding.invariants.mutex_groups`` and
of ``fdr.finite_domain`` on our grounded task (with relevance), our number of variables, and
the number of variables in Fast Downward's own ``output.sas`` (its translator run in a
subprocess on the same files, ``python -m fast_downward.translate``). Both count every
variable, binary ones included; fewer variables means larger groups were found. The times are
measured in this process; Fast Downward's translator time includes its own grounding.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from adlne.grounding import ground
from adlne.grounding.fdr import finite_domain
from adlne.grounding.invariants import mutex_groups
from adlne.pddl import load_pddl

from .lmcut_fd import ROOT, tasks

RESULTS = ROOT / "benchmarks" / "results" / "invariants.json"


def fd_variables(domain: Path, problem: Path, timeout: float = 120.0) -> tuple[int | None, float]:
    """The number of variables of Fast Downward's translation (None if it failed) and its seconds."""
    with tempfile.TemporaryDirectory(prefix="fdt-") as scratch:
        sas = Path(scratch) / "output.sas"
        t0 = time.perf_counter()
        try:
            subprocess.run([sys.executable, "-m", "fast_downward.translate", str(domain), str(problem),
                            "--sas-file", str(sas)], cwd=scratch, capture_output=True, timeout=timeout)
        except subprocess.TimeoutExpired:
            return None, time.perf_counter() - t0
        seconds = time.perf_counter() - t0
        if not sas.is_file():
            return None, seconds
        lines = sas.read_text(encoding="utf-8").splitlines()
        return int(lines[lines.index("end_metric") + 1]), seconds


def measure(name: str, domain: Path, problem: Path) -> dict:
    """One task's row (see the module docstring)."""
    task = ground(load_pddl(domain, problem), relevance=True)
    t0 = time.perf_counter()
    groups = mutex_groups(task)
    t1 = time.perf_counter()
    fd = finite_domain(task, groups)
    t2 = time.perf_counter()
    theirs, fd_seconds = fd_variables(domain, problem)
    return {"task": name, "atoms": len(task.atoms), "operators": len(task.operators),
            "groups": len(groups), "variables": len(fd.variables),
            "binary": sum(v.size == 2 for v in fd.variables),
            "invariant_seconds": round(t1 - t0, 3), "fdr_seconds": round(t2 - t1, 3),
            "fd_variables": theirs, "fd_translate_seconds": round(fd_seconds, 2)}


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=RESULTS)
    parser.add_argument("--only", default="", help="only the tasks whose name contains this")
    args = parser.parse_args(argv)
    rows = []
    for name, domain, problem in tasks():
        if args.only in name:
            row = measure(name, domain, problem)
            rows.append(row)
            print(f"{name}: {row['variables']} variables (Fast Downward {row['fd_variables']}), "
                  f"{row['groups']} groups in {row['invariant_seconds']}s + {row['fdr_seconds']}s", flush=True)
    same = sum(r["variables"] == r["fd_variables"] for r in rows)
    fewer = sum(r["fd_variables"] is not None and r["variables"] < r["fd_variables"] for r in rows)
    print(f"{len(rows)} tasks: as many variables as Fast Downward on {same}, fewer on {fewer}, "
          f"more on {len(rows) - same - fewer}; slowest synthesis "
          f"{max((r['invariant_seconds'] for r in rows), default=0)}s")
    args.out.write_text(json.dumps(rows, indent=1) + "\n", encoding="utf-8")


if __name__ == "__main__":
    main()

"""The ``sat`` backend at scale on generated inputs, against a baseline tree and Fast Downward in
the same run.

    python -m benchmarks.sat_scale [--base DIR] [--sizes 50,100,200] [--balls 4,6,8]
                                   [--timeout SECONDS] [--no-fd] [--out FILE]

Families: the vault of thesis 4.1 (``examples/vault.adl -D N=n``, optimal plans of ``2N + 3``;
each ``moveTo`` deletes ``N`` cabinets) and gripper (the IPC-1998 STRIPS domain, written here
for ``b`` balls; optimal plans of ``4b - 1`` for even ``b``). Every run is a child process of
``planners solve ... --backend sat --json`` (this tree, and ``--base DIR``: another tree, e.g.
``git archive 61ce59e | tar -x -C /tmp/base-sat``, on ``PYTHONPATH``), so wall and CPU seconds
(the child's resource usage) count the same things; Fast Downward runs ``astar(lmcut())`` on our
PDDL export (vault) or the generated files (gripper). Ratios are each solver's seconds over
``sat``'s. Results go to ``benchmarks/results/sat_scale.json``.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

from planners.testing.pddl_families import write_gripper

from . import fast_downward
from .child import measured, run_timed

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results"
VAULT = ROOT / "examples" / "vault.adl"




def run_sat(tree: Path, args: list[str], timeout: float) -> dict[str, Any]:
    """``planners solve ARGS --backend sat --json`` with ``tree`` first on the path: status, length,
    wall and CPU seconds of the child, and its phases."""
    cmd = [sys.executable, "-m", "planners.cli", "solve", *args, "--backend", "sat", "--json",
           "--timeout", str(timeout)]
    proc = run_timed(cmd, timeout=timeout + 30, env={**os.environ, "PYTHONPATH": str(tree)})
    rec: dict[str, Any] = {"wall": round(proc.wall, 3), "cpu": round(proc.cpu, 3)}
    try:
        out = json.loads(proc.stdout)
    except json.JSONDecodeError:
        return {**rec, "status": "error", "reason": (proc.stderr or proc.stdout).strip()[-300:]}
    details = out.get("details", {})
    rec.update(status=out.get("status"), length=out.get("length"), phases=details.get("seconds"),
               clauses=details.get("clauses"), lower_bound=(details.get("lower_bound") or {}).get("value"))
    return rec


def run_fd(domain: Path, problem: Path, timeout: float) -> dict[str, Any]:
    """Fast Downward's ``astar(lmcut())`` (wall seconds of the driver, CPU of its children)."""
    r, _, cpu = measured(lambda: fast_downward.run(domain, problem, "astar(lmcut())", timeout))
    return {"status": r.status, "length": r.length, "wall": round(r.seconds, 3), "cpu": round(cpu, 3),
            **({"reason": r.details["reason"]} if "reason" in r.details else {})}


def cases(sizes: list[int], balls: list[int], scratch: Path) -> list[tuple[str, list[str], tuple[Path, Path]]]:
    """(name, the solve command's arguments, PDDL files for Fast Downward) of every problem."""
    out = []
    for n in sizes:
        domain, problem = scratch / f"vault{n}" / "domain.pddl", scratch / f"vault{n}" / "problem.pddl"
        export = [sys.executable, "-m", "planners.cli", "export", str(VAULT), "-D", f"N={n}", "--to", "pddl",
                  "-o", str(scratch / f"vault{n}")]
        subprocess.run(export, env={**os.environ, "PYTHONPATH": str(ROOT)}, capture_output=True, text=True)
        out.append((f"vault N={n}", [str(VAULT), "-D", f"N={n}"], (domain, problem)))
    for b in balls:
        domain, problem = write_gripper(scratch, b)
        out.append((f"gripper balls={b}", [str(domain), str(problem)], (domain, problem)))
    return out


def ratio(other: dict[str, Any], sat: dict[str, Any], key: str) -> str:
    if other.get("status") != "plan" or sat.get("status") != "plan" or not sat[key]:
        return "-"
    return f"{other[key] / sat[key]:.2f}"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--base", type=Path, help="a baseline tree (its sat on PYTHONPATH)")
    ap.add_argument("--sizes", default="50,100,200")
    ap.add_argument("--balls", default="4,6,8")
    ap.add_argument("--timeout", type=float, default=60.0)
    ap.add_argument("--no-fd", action="store_true")
    ap.add_argument("--out", type=Path, default=RESULTS / "sat_scale.json")
    ns = ap.parse_args(argv)
    sizes = [int(x) for x in ns.sizes.split(",") if x]
    balls = [int(x) for x in ns.balls.split(",") if x]
    rows = []
    with tempfile.TemporaryDirectory(prefix="sat-scale-") as tmp:
        for name, args, pddl in cases(sizes, balls, Path(tmp)):
            row: dict[str, Any] = {"problem": name, "sat": run_sat(ROOT, args, ns.timeout)}
            if ns.base is not None:
                row["base"] = run_sat(ns.base.resolve(), args, ns.timeout)
            if not ns.no_fd:
                row["fd"] = run_fd(*pddl, ns.timeout) if pddl[1].is_file() else {
                    "status": "error", "reason": "no PDDL export"}
            rows.append(row)
            line = [f"{name:<18}"]
            for key in ("sat", "base", "fd"):
                if key in row:
                    r = row[key]
                    line.append(f"{key} {r['status']} {r.get('length')} {r['wall']:.2f}s wall {r['cpu']:.2f}s cpu"
                                + ("" if key == "sat" else f" (x{ratio(r, row['sat'], 'wall')} wall, "
                                   f"x{ratio(r, row['sat'], 'cpu')} cpu)"))
            print(" | ".join(line), flush=True)
    command = "python -m benchmarks.sat_scale " + " ".join(argv if argv is not None else sys.argv[1:])
    ns.out.parent.mkdir(parents=True, exist_ok=True)
    ns.out.write_text(json.dumps({"command": command.strip(), "when": datetime.now(timezone.utc).isoformat(),
                                  "timeout": ns.timeout, "rows": rows}, indent=1) + "\n", encoding="utf-8")
    print(f"results: {ns.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

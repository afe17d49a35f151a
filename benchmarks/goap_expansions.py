"""Blind and h_max expansions of ``goap`` A* against Fast Downward's on the smallest STRIPS tasks.

    python -m benchmarks.goap_expansions [--count 12] [--timeout 20]

Fast Downward runs ``astar(blind())`` on every task of ``../shared/benchmarks/external/strips``
(``benchmarks.fast_downward``); the ``--count`` tasks with the fewest expansions it needs are
"the smallest". On those, Fast Downward's ``astar(hmax())`` and our A* with
``heuristic=blind`` and ``heuristic=hmax`` run (ours in this process, from the PDDL files, with
relevance analysis as by default). Both count the goal state's expansion; "until last jump" is the
count before the last f-layer, which tie-breaking inside that layer does not change. Printed
and written to ``benchmarks/results/goap_expansions.md`` (and ``.json``).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from adlne.limits import Deadline
from adlne.pddl import load_pddl
from planners.backends.goap import GOAPBackend
from planners.base import solve

from . import fast_downward

ROOT = Path(__file__).resolve().parents[1]
STRIPS = ROOT.parent / "shared" / "benchmarks" / "external" / "strips"
RESULTS = ROOT / "benchmarks" / "results" / "goap_expansions"


def fd(domain: Path, problem: Path, search: str, timeout: float) -> dict:
    """Fast Downward's status, cost, expansions and expansions until the last jump."""
    r = fast_downward.run(domain, problem, search, timeout)
    return {"status": r.status, "cost": r.cost, "expansions": r.expansions,
            "until_last_jump": r.details.get("until_last_jump")}


def ours(domain: Path, problem: Path, heuristic: str, timeout: float) -> dict:
    """Our A* with ``heuristic``: status, cost, expansions, until the last jump."""
    deadline = Deadline(timeout)
    r = solve(GOAPBackend(), load_pddl(domain, problem, deadline), {"heuristic": heuristic}, deadline)
    return {"status": r.status.value, "cost": r.cost, "expansions": r.details.get("expansions"),
            "until_last_jump": r.details.get("until_last_jump")}


def ratio(a: dict, b: dict, key: str) -> str:
    """``a[key] / b[key]`` to two decimals, or ``-``."""
    return f"{a[key] / b[key]:.2f}" if a.get(key) and b.get(key) else "-"


def markdown(rows: list[dict], command: str) -> str:
    """The README table."""
    lines = [f"`{command}`:", "",
             "| task | FD blind | ours blind | ratio | ratio until last jump | FD h_max | ours h_max | ratio "
             "| ratio until last jump |", "|---|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in rows:
        cells = [r["name"]]
        for h in ("blind", "hmax"):
            a, b = r["ours_" + h], r["fd_" + h]
            cells += [str(b["expansions"]), str(a["expansions"]), ratio(a, b, "expansions"),
                      ratio(a, b, "until_last_jump")]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--count", type=int, default=12)
    ap.add_argument("--timeout", type=float, default=20.0)
    args = ap.parse_args()
    found = []
    for d in sorted(p for p in STRIPS.iterdir() if p.is_dir()):
        for problem in sorted(d.glob("task*.pddl")):
            r = fd(d / "domain.pddl", problem, "astar(blind())", args.timeout)
            print(f"{d.name}/{problem.stem} FD blind {r['status']} {r['expansions']}", flush=True)
            if r["status"] == "plan":
                found.append((r["expansions"], f"{d.name}/{problem.stem}", d / "domain.pddl", problem, r))
    rows = []
    for _, name, domain, problem, blind in sorted(found)[:args.count]:
        row = {"name": name, "fd_blind": blind, "fd_hmax": fd(domain, problem, "astar(hmax())", args.timeout),
               "ours_blind": ours(domain, problem, "blind", args.timeout),
               "ours_hmax": ours(domain, problem, "hmax", args.timeout)}
        rows.append(row)
        print(name, {k: v for k, v in row.items() if k != "name"}, flush=True)
    command = "python -m benchmarks.goap_expansions" + (f" --count {args.count}" if args.count != 12 else "")
    text = markdown(rows, command)
    print(text)
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    Path(str(RESULTS) + ".md").write_text(text, encoding="utf-8")
    Path(str(RESULTS) + ".json").write_text(json.dumps(rows, indent=1) + "\n", encoding="utf-8")


if __name__ == "__main__":
    main()

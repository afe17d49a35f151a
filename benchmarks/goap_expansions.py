"""Blind and h_max expansions of ``goap`` A* against Fast Downward's on the smallest STRIPS tasks.

    python -m benchmarks.goap_expansions [--count 12] [--timeout 20]
    python -m benchmarks.goap_expansions --orders

Fast Downward runs ``astar(blind())`` on every task of ``../shared/benchmarks/external/strips``
(``benchmarks.fast_downward``); the ``--count`` tasks with the fewest expansions it needs are
"the smallest". On those, Fast Downward's ``astar(hmax())`` and our A* with
``heuristic=blind`` and ``heuristic=hmax`` run (ours in this process, from the PDDL files, with
relevance analysis as by default). Both count the goal state's expansion; "until last jump" is the
count before the last f-layer, which tie-breaking inside that layer does not change. Printed
and written to ``benchmarks/results/goap_expansions.md`` (and ``.json``).

``--orders`` instead compares, on every STRIPS task, our operators in Fast Downward's successor
order (``goap.fd_order``) with the order read from its translator's ``output.sas``
(``translator_order``) and prints ``same`` or where they first differ.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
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


def translator_order(domain: Path, problem: Path) -> list[str]:
    """Fast Downward's operators in its successor order: its translator's ``output.sas``, the
    operators stably sorted by their ``(variable, value)`` preconditions (prevail conditions and
    effects' old values), as its successor generator factory sorts them."""
    with tempfile.TemporaryDirectory(prefix="fd-order-") as scratch:
        subprocess.run([sys.executable, str(fast_downward.driver()), "--translate", str(Path(domain).resolve()),
                        str(Path(problem).resolve())], cwd=scratch, capture_output=True, check=True)
        lines = (Path(scratch) / "output.sas").read_text().splitlines()
    ops, i = [], 0
    while i < len(lines):
        if lines[i] != "begin_operator":
            i += 1
            continue
        name, n_pre = lines[i + 1], int(lines[i + 2])
        pre = [tuple(map(int, lines[i + 3 + k].split())) for k in range(n_pre)]
        j = i + 3 + n_pre
        for k in range(int(lines[j])):
            parts = list(map(int, lines[j + 1 + k].split()))
            var, old = parts[1 + 2 * parts[0]], parts[2 + 2 * parts[0]]
            if old != -1:
                pre.append((var, old))
        ops.append((sorted(pre), f"({name})"))
        i = j + 1 + int(lines[j])
    return [name for _, name in sorted(ops, key=lambda o: o[0])]   # stable: file order breaks ties


def our_order(domain: Path, problem: Path) -> list[str]:
    """Our operators' PDDL names in Fast Downward's successor order (``fd_order``)."""
    from adlne.grounding import ground
    from planners.backends.goap.fd_order import in_fd_order

    model = load_pddl(domain, problem)
    source = {a.name: a.source_name for a in model.actions}
    return [source[o.action] for o in in_fd_order(ground(model, relevance=True), model).operators]


def compare_orders() -> None:
    """Print, per STRIPS task, whether our order is the translator's (ours may keep operators it
    proves never apply, e.g. blocks' ``stack b b``; they are left out of the comparison)."""
    same = 0
    tasks = [(d, p) for d in sorted(p for p in STRIPS.iterdir() if p.is_dir()) for p in sorted(d.glob("task*.pddl"))]
    for d, problem in tasks:
        theirs = translator_order(d / "domain.pddl", problem)
        keep = set(theirs)
        ours = [n for n in our_order(d / "domain.pddl", problem) if n in keep]
        first = next((k for k, (a, b) in enumerate(zip(ours, theirs)) if a != b), None)
        same += ours == theirs
        print(f"{d.name}/{problem.stem}: " + ("same" if ours == theirs else
                                               f"first differs at {first}: {ours[first]} vs {theirs[first]}"), flush=True)
    print(f"{same} of {len(tasks)} the same")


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
    ap.add_argument("--orders", action="store_true", help="compare the operator orders instead")
    args = ap.parse_args()
    if args.orders:
        compare_orders()
        return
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

"""Strong, strong-cyclic (fair outcomes) and the window encoding on the shared FOND problems.

    python -m benchmarks.fair_fond [--timeout S] [--domains acrobatics,faults,...]

Each problem of ``../shared/benchmarks/external/fond/`` (its ``domain-fixed.pddl`` where there
is one, the matching ``d_*`` file for faults and st_faults) is solved by ``planners solve
--backend gr1 --opt realizability_only=true`` in its own command under ``--timeout``, three
times: no fairness (strong plans), ``--opt fairness=outcomes`` (exact strong-cyclic, docs/fair.md)
and ``--opt fairness=window`` (the earlier sound encoding). Printed as a Markdown table: each
status with its wall-clock seconds, and the ratio window / outcomes where both decide (the
baseline runs in the same command; the machine is shared, so compare ratios).
"""

from __future__ import annotations

import argparse
import json
import math
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
FOND = ROOT.parent / "shared" / "benchmarks" / "external" / "fond"
MODES = (("strong", ()), ("outcomes", ("--opt", "fairness=outcomes")), ("window", ("--opt", "fairness=window")))
SKIP = ("corner-cases",)      # several folders of their own; see the fond README


def problems(domains: list[str] | None) -> list[tuple[Path, Path]]:
    """(domain file, problem file) of every shared FOND problem, by folder and name."""
    out = []
    for folder in sorted(p for p in FOND.iterdir() if p.is_dir() and p.name not in SKIP):
        if domains and folder.name not in domains:
            continue
        for problem in sorted(folder.glob("p*.pddl")):
            if folder.name in ("faults", "st_faults"):
                k = problem.stem[2:]
                domain = folder / (f"d_{k}-fixed.pddl" if folder.name == "faults" else f"d_{k}.pddl")
            else:
                fixed = folder / "domain-fixed.pddl"
                domain = fixed if fixed.exists() else folder / "domain.pddl"
            out.append((domain, problem))
    return out


def run(domain: Path, problem: Path, extra: tuple[str, ...], timeout: float) -> tuple[str, float]:
    """One ``planners solve`` command: its status and wall-clock seconds."""
    cmd = [sys.executable, "-m", "planners.cli", "solve", str(domain), str(problem), "--backend", "gr1",
           "--opt", "realizability_only=true", "--timeout", str(timeout), "--json", *extra]
    start = time.perf_counter()
    try:
        done = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout + 60)
    except subprocess.TimeoutExpired:
        return "killed", time.perf_counter() - start
    seconds = time.perf_counter() - start
    try:
        return json.loads(done.stdout.splitlines()[-1])["status"], seconds
    except (IndexError, ValueError, KeyError):
        return f"error (exit {done.returncode})", seconds


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--timeout", type=float, default=60.0)
    parser.add_argument("--domains", default="", help="comma-separated folder names (default: all)")
    args = parser.parse_args(argv)
    if not FOND.is_dir():
        print(f"{FOND} is absent: nothing to run", file=sys.stderr)
        return 1
    print("| problem | strong | strong-cyclic (fairness=outcomes) | fairness=window | window / outcomes |")
    print("|---|---|---|---|---|")
    ratios = []
    for domain, problem in problems([d for d in args.domains.split(",") if d]):
        cells, seconds = [], {}
        for mode, extra in MODES:
            status, s = run(domain, problem, extra, args.timeout)
            cells.append(f"{status} {s:.1f} s")
            seconds[mode] = s if status in ("realizable", "unrealizable") else None
        ratio = ""
        if seconds["window"] and seconds["outcomes"]:
            ratios.append(seconds["window"] / seconds["outcomes"])
            ratio = f"{ratios[-1]:.2f}"
        print(f"| {problem.parent.name}/{problem.stem} | " + " | ".join(cells) + f" | {ratio} |", flush=True)
    if ratios:
        gm = math.exp(sum(math.log(r) for r in ratios) / len(ratios))
        print(f"\ngeometric mean of window / outcomes over {len(ratios)} problems both decide: {gm:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

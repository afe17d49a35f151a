"""Loading and the shared stages per stage on generated sizes: this checkout against a baseline, in one loop.

    python -m benchmarks.loading --baseline /tmp/base [--rounds 3] [--only vault500,grid10k]

(``/tmp/base``: another checkout, e.g. ``git archive 61ce59e | tar -x -C /tmp/base``.) Each round
runs, per generated input, one fresh process of this checkout and one of the baseline (the same
interpreter with the baseline first on ``PYTHONPATH``), one after the other, so the load of the
machine falls on both alike. A process times, in CPU seconds (``time.process_time``), the
stages every backend shares: ``parse`` (``adlne.parse.parse_text``), ``resolve`` (the loader
from the syntax tree to the ``Model``), ``check`` (``check_model``), ``translate`` (``to_gr1``),
``ground`` (``adlne.grounding.ground``), ``mutex`` (``mutex_groups``) and ``relaxed``
(``relaxed_reachable``), and says what it built (variables, actions, operators, groups), which
must agree between the two. Per stage: the median over the rounds, and ours / baseline.
Results: ``benchmarks/results/loading.json``. The inputs:

- ``vaultN``: ``examples/vault.adl`` with ``-D N=...`` (each ``moveTo[X]`` quantifies over every
  other cabinet: N^2 literals);
- ``gridK``: a W x W grid world with a move per cell and direction (about 4 W^2 SYS actions,
  W^2 Boolean cells, a quantified Init);
- ``countersN``: N integer counters with an increment action each;
- ``deepM``: a file of M kB of long conjunctions (the parse; ``deep10000`` is 10 MB).

The parse's rate is given in tokens per second (``tokens/s``): the file's tokens, lark's
terminals as ``adlne.fastlex`` counts them, over the parse's CPU seconds.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path
from typing import Any, Callable

ROOT = Path(__file__).resolve().parent.parent
STAGES = ("parse", "resolve", "check", "translate", "ground", "mutex", "relaxed")


def vault(n: int) -> str:
    """The vault example with N cabinets."""
    text = (ROOT / "examples" / "vault.adl").read_text()
    return text.replace("const N = 5", f"const N = {n}")


def grid(width: int) -> str:
    """A ``width`` x ``width`` grid: ``at[X][Y]``, one move action per cell and direction."""
    moves = []
    for name, dx, dy, cond in (("right", 1, 0, "X < W"), ("left", -1, 0, "X > 1"),
                               ("up", 0, 1, "Y < W"), ("down", 0, -1, "Y > 1")):
        nx = "X" if dx == 0 else f"X {'+' if dx > 0 else '-'} 1"
        ny = "Y" if dy == 0 else f"Y {'+' if dy > 0 else '-'} 1"
        moves.append(f"Action({name}[X][Y], SYS,\n  PRECOND: {{at[X][Y], !blocked[{nx}][{ny}]}}\n"
                     f"  EFFECT: {{!at[X][Y], at[{nx}][{ny}]}})\n  s.t. X in 1..W, Y in 1..W, {cond}\n")
    return (f"domain grid\nconst W = {width}\nvar at[1..W][1..W]: bool\nvar blocked[1..W][1..W]: bool\n"
            "Init({at[1][1], forall X in 1..W: forall Y in 1..W, X + Y > 2: !at[X][Y],\n"
            "      forall X in 1..W: forall Y in 1..W: !blocked[X][Y]})\n" + "".join(moves)
            + "Goal({at[W][W]})\n")


def counters(n: int) -> str:
    """N integer counters 0..3, one increment action each (the finite-domain atoms and groups)."""
    return (f"domain counters\nconst N = {n}\nvar c[1..N]: 0..3\nInit({{forall X in 1..N: c[X] = 0}})\n"
            "Action(inc[X], SYS,\n  PRECOND: {c[X] < 3}\n  EFFECT: {c[X] = c[X] + 1})\n  s.t. X in 1..N\n"
            "Goal({forall X in 1..N: c[X] = 3})\n")


def deep(kb: int) -> str:
    """About ``kb`` kilobytes of Goals, each a conjunction of 100 literals (the parse's tokens)."""
    lines = ["var x[1..100]: bool"]
    line = "Goal({" + " & ".join(f"x[{i}]" for i in range(1, 101)) + "})"
    lines += [line] * max(1, kb * 1024 // len(line))
    return "\n".join(lines) + "\n"


INPUTS: dict[str, Callable[[], str]] = {
    "vault100": lambda: vault(100), "vault500": lambda: vault(500),
    "grid25": lambda: grid(25), "grid50": lambda: grid(50),
    "counters500": lambda: counters(500), "counters2000": lambda: counters(2000),
    "deep1000": lambda: deep(1000), "deep10000": lambda: deep(10_000),
}
PARSE_ONLY = {"deep1000", "deep10000"}


def _stages(path: str, parse_only: bool) -> dict[str, Any]:
    """The worker: each stage's CPU seconds on one file, and what it built."""
    from adlne import parse
    from adlne.check import check_model
    from adlne.limits import Deadline
    from adlne.load import _Loader
    from adlne.translate_gr1 import to_gr1

    text = Path(path).read_text()
    out: dict[str, Any] = {}

    def timed(stage: str, fn: Callable[[], Any]) -> Any:
        t = time.process_time()
        value = fn()
        out[stage] = time.process_time() - t
        return value

    doc = timed("parse", lambda: parse.parse_text(text, path))
    out["tokens_file_bytes"] = len(text.encode())
    if parse_only:
        out["built"] = f"{len(doc.statements)} statements"
        return out
    model = timed("resolve", lambda: _Loader(doc, {}, Deadline.never()).model())
    warnings = timed("check", lambda: check_model(model))
    spec = timed("translate", lambda: to_gr1(model))
    from adlne.grounding import ground, mutex_groups, relaxed_reachable

    task = timed("ground", lambda: ground(model))
    groups = timed("mutex", lambda: mutex_groups(task))
    reach = timed("relaxed", lambda: relaxed_reachable(task))
    out["built"] = (f"{len(model.variables)} variables, {len(model.actions)} actions, {len(warnings)} "
                    f"warnings, {len(spec.inputs) + len(spec.outputs)} GR(1) variables, {len(task.atoms)} atoms, "
                    f"{len(task.operators)} operators, {len(groups)} mutex groups, "
                    f"{len(reach[0])} reachable atoms")
    return out


def tokens(text: str) -> int:
    """The tokens of ``text`` (lark's terminals: comments and white space are none)."""
    from adlne.fastlex import _lex

    kinds, _, _ = _lex(text, None)
    return len(kinds) - 2              # the two end markers are not the file's


def _run(checkout: Path, path: str, parse_only: bool) -> dict[str, Any]:
    from benchmarks.child import run_worker      # here: the worker runs this file with the baseline's package

    return run_worker(checkout, Path(__file__), "_stages", path, parse_only)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--baseline", type=Path, required=True, help="another checkout of the project")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--only", default="", help="comma-separated inputs (default: all)")
    ap.add_argument("--out", type=Path, default=ROOT / "benchmarks" / "results" / "loading.json")
    args = ap.parse_args(argv)
    names = [n for n in args.only.split(",") if n] or list(INPUTS)
    folder = Path(tempfile.mkdtemp(prefix="planners-loading-"))
    files, counts = {}, {}
    for name in names:
        files[name] = folder / f"{name}.adl"
        text = INPUTS[name]()
        files[name].write_text(text)
        counts[name] = tokens(text)
    runs: dict[str, dict[str, list[dict[str, Any]]]] = {n: {"ours": [], "baseline": []} for n in names}
    try:
        for _ in range(args.rounds):
            for name in names:
                for who, checkout in (("ours", ROOT), ("baseline", args.baseline.resolve())):
                    runs[name][who].append(_run(checkout, str(files[name]), name in PARSE_ONLY))
    finally:
        shutil.rmtree(folder, ignore_errors=True)
    table = []
    for name in names:
        ours, base = runs[name]["ours"], runs[name]["baseline"]
        if ours[0]["built"] != base[0]["built"]:
            raise SystemExit(f"{name}: ours built {ours[0]['built']}, the baseline {base[0]['built']}")
        row: dict[str, Any] = {"input": name, "built": ours[0]["built"], "bytes": ours[0]["tokens_file_bytes"],
                               "tokens": counts[name]}
        for stage in STAGES:
            if stage in ours[0]:
                a = statistics.median(r[stage] for r in ours)
                b = statistics.median(r[stage] for r in base)
                row[stage] = {"ours": round(a, 4), "baseline": round(b, 4),
                              "ratio": round(a / b, 3) if b > 0 else None}
        parse = row["parse"]
        row["tokens_per_second"] = {who: round(counts[name] / parse[who]) if parse[who] > 0 else None
                                    for who in ("ours", "baseline")}
        table.append(row)
        cells = "  ".join(f"{s} {row[s]['ours']:.3f}/{row[s]['baseline']:.3f} ({row[s]['ratio']})"
                          for s in STAGES if s in row)
        rate = row["tokens_per_second"]
        print(f"{name:9s} {cells}\n          {row['built']}; {counts[name]} tokens, "
              f"{rate['ours']}/{rate['baseline']} tokens/s")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps({
        "command": "python -m benchmarks.loading " + " ".join(argv if argv is not None else sys.argv[1:]),
        "ended": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
        "load_average": os.getloadavg(), "python": platform.python_version(), "rounds": args.rounds,
        "seconds": "CPU (time.process_time), median of the rounds; ratio = ours / baseline",
        "rows": table}, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())

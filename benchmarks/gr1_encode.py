"""The GR(1) translation, encoding and Slugs export on generated sizes: this checkout against a baseline.

    python -m benchmarks.gr1_encode --baseline /tmp/base-main [--rounds 3] [--only grid25,vault500]
        [--solve 120]

Each round runs, per input, one fresh process of this checkout and one of the baseline (the
same interpreter with the baseline first on ``PYTHONPATH``), alternating, so the load of the
machine falls on both alike. A process times, in CPU and wall seconds: ``translate``
(``to_gr1``), ``encode`` (the BDD of every ENV_TRANS, SYS_TRANS and fair outcome part on one
``Encoding``, what ``build_game`` and the cores do first), ``rho_e`` (their monolithic
conjunction, for the inputs of ``MONOLITHIC`` only: at grid 50 or 2,000 counters it holds tens of
millions of nodes in either checkout) and ``export`` (``to_structuredslugs``, skipped when the
ENV_TRANS holds more than ``EXPORT_MAX`` frame conjuncts). It counts the frame conjuncts
``v' = v`` of ENV_TRANS and the fair outcomes (occurrences, shared nodes counted at every use:
what a writer or a tree walk sees) and the export's bytes. ``--solve S`` also runs ``planners
solve FILE --backend gr1 --timeout S`` per checkout (status, wall and CPU seconds of the child).
The inputs are ``benchmarks.loading``'s. Results: ``benchmarks/results/gr1_encode.json``.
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
NAMES = ("grid25", "grid50", "counters500", "counters2000", "vault100", "vault500")
MONOLITHIC = {"grid25", "counters500", "vault100", "vault500"}
EXPORT_MAX = 5_000_000
STAGES = ("load", "translate", "encode", "rho_e", "export")


def frame_conjuncts(formulas: list[Any]) -> int:
    """Occurrences of ``v' = v`` in ``formulas``, a shared sub-formula counted at each use."""
    from adlne.expr import Cmp, Var, children

    memo: dict[int, int] = {}
    for root in formulas:
        stack: list[tuple[Any, bool]] = [(root, False)]
        while stack:
            node, done = stack.pop()
            if id(node) in memo:
                continue
            if isinstance(node, Cmp):
                memo[id(node)] = int(isinstance(node.left, Var) and isinstance(node.right, Var)
                                     and node.left.primed and not node.right.primed
                                     and node.left.name == node.right.name)
                continue
            kids = children(node)
            if done or not kids:
                memo[id(node)] = sum(memo[id(k)] for k in kids)
            else:
                stack.append((node, True))
                stack.extend((k, False) for k in kids if id(k) not in memo)
    return sum(memo[id(f)] for f in formulas)


def _stages(path: str, monolithic: bool) -> dict[str, Any]:
    """The worker: each stage's CPU and wall seconds on one file, and what it built."""
    from adlne.load import load_file
    from adlne.slugs import to_structuredslugs
    from adlne.translate_gr1 import to_gr1
    from planners.backends.gr1.encoding import Encoding, conjoin
    from planners.bdd.manager import Manager

    out: dict[str, Any] = {}

    def timed(stage: str, fn: Callable[[], Any]) -> Any:
        cpu, wall = time.process_time(), time.perf_counter()
        value = fn()
        out[stage] = {"cpu": time.process_time() - cpu, "wall": time.perf_counter() - wall}
        return value

    model = timed("load", lambda: load_file(path))
    spec = timed("translate", lambda: to_gr1(model))
    formulas = [p.formula for p in spec.env_trans + spec.fair_outcomes]
    out["frame_conjuncts"] = frame_conjuncts(formulas)
    mgr = Manager("cudd")

    def encode() -> list[Any]:
        enc = Encoding(spec, mgr)
        env = [enc.formula(p.formula) for p in spec.env_trans]
        [enc.formula(p.formula) for p in spec.sys_trans + spec.fair_outcomes]
        return env

    env = timed("encode", encode)
    if monolithic:
        rho = timed("rho_e", lambda: conjoin(mgr, list(env)))
        out["rho_e_nodes"] = len(rho)
    if out["frame_conjuncts"] <= EXPORT_MAX:
        out["export_bytes"] = len(timed("export", lambda: to_structuredslugs(spec)).encode())
    out["built"] = (f"{len(model.variables)} variables, {len(model.actions)} actions, "
                    f"{len(spec.env_trans)} env_trans parts")
    return out


def _run(checkout: Path, path: str, monolithic: bool) -> dict[str, Any]:
    from benchmarks.child import run_worker      # here: the worker runs this file with the baseline's package

    return run_worker(checkout, Path(__file__), "_stages", path, monolithic, timeout=3600)


def _solve(checkout: Path, path: str, seconds: float) -> dict[str, Any]:
    argv = [sys.executable, "-m", "planners", "solve", path, "--backend", "gr1", "--timeout", str(seconds),
            "--json"]
    from benchmarks.child import run_timed

    done = run_timed(argv, checkout, seconds + 120)
    if not done.stdout.strip():
        raise SystemExit(f"{checkout}: {' '.join(argv)}: {done.stderr.strip()[-2000:]}")
    record = json.loads(done.stdout.strip().splitlines()[-1])
    return {"status": record["status"], "wall": round(done.wall, 2), "cpu": round(done.cpu, 2)}


def _median(runs: list[dict[str, Any]], stage: str, what: str) -> float:
    return round(statistics.median(r[stage][what] for r in runs), 3)


def main(argv: list[str] | None = None) -> int:
    from benchmarks.loading import INPUTS

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--baseline", type=Path, required=True, help="another checkout of the project")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--only", default="", help="comma-separated inputs (default: " + ",".join(NAMES) + ")")
    ap.add_argument("--solve", type=float, default=0, help="also `planners solve` each input with this timeout")
    ap.add_argument("--out", type=Path, default=ROOT / "benchmarks" / "results" / "gr1_encode.json")
    args = ap.parse_args(argv)
    names = [n for n in args.only.split(",") if n] or list(NAMES)
    who = (("ours", ROOT), ("baseline", args.baseline.resolve()))
    folder = Path(tempfile.mkdtemp(prefix="planners-gr1-encode-"))
    runs: dict[str, dict[str, list[dict[str, Any]]]] = {n: {w: [] for w, _ in who} for n in names}
    solves: dict[str, dict[str, list[dict[str, Any]]]] = {n: {w: [] for w, _ in who} for n in names}
    try:
        files = {}
        for name in names:
            files[name] = folder / f"{name}.adl"
            files[name].write_text(INPUTS[name]())
        for r in range(args.rounds):
            for name in names:
                for w, checkout in (who if r % 2 == 0 else who[::-1]):
                    runs[name][w].append(_run(checkout, str(files[name]), name in MONOLITHIC))
                    print(f"round {r + 1} {name} {w}: done", file=sys.stderr, flush=True)
                    if args.solve:
                        solves[name][w].append(_solve(checkout, str(files[name]), args.solve))
    finally:
        shutil.rmtree(folder, ignore_errors=True)
    table = []
    for name in names:
        ours, base = runs[name]["ours"], runs[name]["baseline"]
        if ours[0]["built"].split(",")[:2] != base[0]["built"].split(",")[:2]:
            raise SystemExit(f"{name}: ours built {ours[0]['built']}, the baseline {base[0]['built']}")
        row: dict[str, Any] = {"input": name}
        for w, rs in (("ours", ours), ("baseline", base)):
            row[w] = {"built": rs[0]["built"], "frame_conjuncts": rs[0]["frame_conjuncts"],
                      "export_bytes": rs[0].get("export_bytes"), "rho_e_nodes": rs[0].get("rho_e_nodes"),
                      **{s: {"cpu": _median(rs, s, "cpu"), "wall": _median(rs, s, "wall")}
                         for s in STAGES if s in rs[0]}}
            if args.solve:
                row[w]["solve"] = solves[name][w]
        table.append(row)
        for w in ("ours", "baseline"):
            x = row[w]
            cells = "  ".join(f"{s} {x[s]['cpu']:.2f}/{x[s]['wall']:.2f}" for s in STAGES if s in x)
            print(f"{name:13s} {w:8s} {cells}  frames {x['frame_conjuncts']:,}  export "
                  f"{x['export_bytes'] if x['export_bytes'] is not None else '-'} B  rho_e "
                  f"{x['rho_e_nodes'] if x['rho_e_nodes'] is not None else '-'} nodes"
                  + (f"  solve {x['solve']}" if args.solve else ""))
    command = " ".join(["python -m benchmarks.gr1_encode", *(sys.argv[1:] if argv is None else argv)])
    result = dict(command=command, ended=time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
                  load_average=list(os.getloadavg()), python=platform.python_version(),
                  rounds=args.rounds, rows=table,
                  seconds="CPU/wall per stage, median of the rounds (one fresh process each, alternating)")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(result, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Speed of the ``gr1`` backend, with its peers run in the same command, as ratios.

    python -m benchmarks.gr1_bench            # everything (a few minutes)
    python -m benchmarks.gr1_bench --quick    # small sizes only
    python -m benchmarks.gr1_bench --vault --timeout 60   # the vault, world form against full form
    python -m benchmarks.gr1_bench --navigation 3         # dynamic navigation, 3 runs in process (CPU)
    python -m benchmarks.gr1_bench --grid-sizes 128,256   # grid realizability in process (CPU), N = 128, 256

Sections: the grid game (``gr1_families.grid_game``, N x N, one obstacle, two corners) beside
omega's GR(1) solver on the same ``GR1Spec`` (``omega_peer``; ratio omega / ours, the target is
at least 10 and N = 64 within 3 s); the switching protocol's nine cases of thesis table 4.5 with
the thesis's automaton sizes beside ours (case 9 within 5 s); the vault for N = 5, 10, 15, 20;
and Slugs' ``EvasionOnGrid/basicEvasion`` (the target is 30 s). When the environment variable
``SLUGS`` names a Slugs binary (and its ``tools/StructuredSlugsParser/compiler.py`` is found, or
``SLUGS_COMPILER`` names it), Slugs runs on our Slugs export of every game in the same command
and the table shows ours / Slugs; without it, the two Slugs times of issue 3 are shown, labelled
as quoted. ``benchmarks.slugs_bench`` is the full side-by-side table, process against process.
Each run of ours also builds the explicit automaton and writes it as JSON (``strategy_json``),
so the table shows the building's share of the synthesis (phases ``automaton``, its size, and
``export``, its states and edges, against ``encode``, ``fixpoint`` and ``strategy``; the
writing is the phase ``write``); the targets and omega's ratio leave building and writing out.
Results go to ``benchmarks/results/gr1.json``. Timings are wall-clock seconds of one run each
(after one warm-up run that loads CUDD); the machine is shared, so compare ratios.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import os
import platform
import shutil
import sys
import tempfile
import time
from pathlib import Path
from typing import Any, Callable

from adlne.gr1spec import GR1Spec
from adlne.load import load_file
from adlne.translate_gr1 import to_gr1
from planners.backends.gr1 import GR1Backend

from .gr1_families import grid_game

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results" / "gr1.json"
EVASION = ROOT.parent / "shared" / "benchmarks" / "external" / "slugs" / "EvasionOnGrid" / "basicEvasion.structuredslugs"
THESIS_SIZES = {1: 187, 2: 192, 3: 187, 4: 199, 5: 1299, 6: 1514, 7: 1745, 8: 2021, 9: 19105}
# Quoted, not measured by this command: Slugs' times reported in issue 3 (an earlier session's run
# on this machine type). With SLUGS set, Slugs runs here and its measured time is shown instead.
SLUGS_QUOTED_SECONDS = {"switching case 9": 48.0, "basicEvasion": 277.0}
SLUGS_QUOTE_SOURCE = "quoted from issue 3, not measured here"
TARGETS = {"grid 64": 3.0, "switching case 9": 5.0, "basicEvasion": 30.0}


def ours(spec: GR1Spec, timeout: float, options: dict[str, str] | None = None) -> dict[str, Any]:
    """One run of the gr1 backend (realizability and strategy; with ``strategy_json`` also the
    explicit automaton, written as JSON): wall seconds, phases, and the automaton's share."""
    start = time.perf_counter()
    r = GR1Backend().solve_spec(spec, options or {}, deadline=timeout)
    seconds = time.perf_counter() - start
    d = r.details
    phases = d.get("seconds") or {}
    synthesis = sum(phases.get(k, 0.0) for k in ("encode", "fixpoint", "strategy"))
    out = {"status": r.status.value, "seconds": round(seconds, 3), "strategy_states": d.get("strategy_states"),
           "cpre_calls": d.get("cpre_calls"), "phases": phases, "bdd_nodes": d.get("bdd_nodes"),
           "reason": d.get("reason", "")}
    if "export" in phases and synthesis:
        out["synthesis_seconds"] = round(synthesis, 3)
        out["automaton_share"] = round((phases.get("automaton", 0.0) + phases["export"]) / synthesis, 3)
    return out


def export_options(folder: str) -> dict[str, str]:
    """Options that also build and write the explicit automaton (up to a million states)."""
    return {"strategy_json": os.path.join(folder, "strategy.json"), "max_strategy_states": "1000000"}


def _omega_worker(n: int, queue: Any) -> None:
    from .omega_peer import solve_omega
    start = time.perf_counter()
    out = solve_omega(grid_game(n))
    queue.put({"status": out["status"], "seconds": round(time.perf_counter() - start, 3),
               "phases": out["details"]["seconds"]})


def omega_grid(n: int, timeout: float) -> dict[str, Any]:
    """omega on the grid game of size ``n``, in a child process with a time limit."""
    try:
        import omega  # noqa: F401
    except ImportError:
        return {"status": "absent", "seconds": None}
    ctx = mp.get_context("fork")
    queue = ctx.Queue()
    proc = ctx.Process(target=_omega_worker, args=(n, queue))
    start = time.perf_counter()
    proc.start()
    proc.join(timeout)
    if proc.is_alive():
        proc.terminate()
        proc.join()
        return {"status": "timeout", "seconds": round(time.perf_counter() - start, 3)}
    return queue.get() if not queue.empty() else {"status": "error", "seconds": None}


def slugs(spec: GR1Spec | None, timeout: float, source: Path | None = None) -> dict[str, Any] | None:
    """Slugs (``$SLUGS``, ``--explicitStrategy``) on our export of ``spec`` (or on ``source``), or None without it."""
    from adlne.slugs.peer import slugs_on_spec, slugs_unavailable
    if slugs_unavailable():
        return None
    run = slugs_on_spec(spec, True, timeout, source)
    return {"status": run.status, "seconds": round(run.seconds, 3), "strategy_states": run.strategy_states,
            "reason": run.reason}


def _synthesis(row: dict[str, Any]) -> float:
    """Our seconds without the explicit automaton (built: ``export``, written: ``write``), as
    omega and the targets build none."""
    o = row["ours"]
    ph = o.get("phases") or {}
    return round(o["seconds"] - ph.get("export", 0.0) - ph.get("write", 0.0), 3)


def _ratio(a: float | None, b: float | None) -> float | None:
    return round(a / b, 2) if a and b else None


def campaign(quick: bool, timeout: float, omega_timeout: float) -> list[dict[str, Any]]:
    """Run every section; one row per problem."""
    rows: list[dict[str, Any]] = []
    folder = tempfile.mkdtemp(prefix="gr1-bench-")

    def add(section: str, name: str, make: Callable[[], GR1Spec], extra: dict[str, Any] | None = None,
            source: Path | None = None) -> dict[str, Any]:
        spec = make()
        row = {"section": section, "name": name, "ours": ours(spec, timeout, export_options(folder))}
        peer = slugs(spec, timeout, source)
        if peer is not None:
            row["slugs"] = peer
            row["ours_over_slugs"] = _ratio(row["ours"]["seconds"], peer.get("seconds"))
        row.update(extra or {})
        if name in TARGETS:
            row["target_seconds"] = TARGETS[name]
            row["meets_target"] = row["ours"]["status"] != "timeout" and _synthesis(row) <= TARGETS[name]
        if name in SLUGS_QUOTED_SECONDS and peer is None:
            row["slugs_quoted_seconds"] = SLUGS_QUOTED_SECONDS[name]
            row["slugs_quote_source"] = SLUGS_QUOTE_SOURCE
        rows.append(row)
        print(_line(row), flush=True)
        return row

    ours(grid_game(4), timeout)  # warm-up: load CUDD once
    for n in ((8, 16, 32) if quick else (8, 16, 32, 64)):
        row = add("grid", f"grid {n}", lambda n=n: grid_game(n))
        om = omega_grid(n, omega_timeout)
        row["omega"] = om
        row["omega_over_ours"] = _ratio(om.get("seconds"), _synthesis(row))
        if om["status"] == "timeout":
            row["omega_over_ours"] = f">{_ratio(om['seconds'], _synthesis(row))}"
        print(f"    omega: {om['status']} {om.get('seconds')} s, omega / ours = {row['omega_over_ours']}", flush=True)
    for k in (range(1, 10) if not quick else (1, 5, 9)):
        path = ROOT / "examples" / "switching" / f"case{k}.adl"
        add("switching", f"switching case {k}", lambda p=path: to_gr1(load_file(p)),
            {"thesis_strategy_states": THESIS_SIZES[k]})
    for n in ((5, 10) if quick else (5, 10, 15, 20)):
        add("vault", f"vault {n}", lambda n=n: to_gr1(load_file(ROOT / "examples" / "vault.adl", {"N": n})))
    if EVASION.is_file() and not quick:
        from adlne.slugs import read_slugs_file
        add("slugs", "basicEvasion", lambda: read_slugs_file(EVASION), source=EVASION)
    shutil.rmtree(folder, ignore_errors=True)
    return rows


def markdown(rows: list[dict[str, Any]]) -> str:
    """The campaign as a Markdown table (seconds in this process; the automaton's share of the synthesis)."""
    lines = ["| problem | ours (s) | without the explicit automaton (s) | automaton / synthesis | strategy states | peer / target |",
             "|---|---:|---:|---:|---:|---|"]
    for row in rows:
        o = row["ours"]
        share = f"{100 * o['automaton_share']:.1f}%" if "automaton_share" in o else "-"
        seconds = f"{o['seconds']}" + ("" if o["status"] in ("realizable", "unrealizable") else f" ({o['status']})")
        notes = []
        if "omega" in row:
            om = row["omega"]
            notes.append(f"omega {om.get('seconds')} s ({om['status']}): omega / ours = {row['omega_over_ours']}")
        if "thesis_strategy_states" in row:
            notes.append(f"thesis automaton {row['thesis_strategy_states']}")
        if "slugs" in row:
            notes.append(f"Slugs {row['slugs'].get('seconds')} s ({row['slugs']['status']}): ours / Slugs = "
                         f"{row['ours_over_slugs']}")
        if "slugs_quoted_seconds" in row:
            notes.append(f"Slugs {row['slugs_quoted_seconds']} s ({row['slugs_quote_source']})")
        if "target_seconds" in row:
            notes.append(f"target {row['target_seconds']} s: {'met' if row['meets_target'] else 'missed'}")
        lines.append(f"| {row['name']} | {seconds} | {_synthesis(row)} | {share} "
                     f"| {o.get('strategy_states') or '-'} | {'; '.join(notes)} |")
    return "\n".join(lines) + "\n"


def _line(row: dict[str, Any]) -> str:
    o = row["ours"]
    parts = [f"{row['name']:<20}", f"{o['status']:<12}", f"{o['seconds']:>8.2f} s",
             f"states {o['strategy_states'] if o['strategy_states'] is not None else '-':>7}",
             f"cpre {o['cpre_calls'] if o['cpre_calls'] is not None else '-':>6}"]
    if "thesis_strategy_states" in row:
        parts.append(f"thesis {row['thesis_strategy_states']:>6}")
    if "target_seconds" in row:
        parts.append(f"target {row['target_seconds']} s: {'met' if row['meets_target'] else 'MISSED'}")
    if "slugs_quoted_seconds" in row:
        parts.append(f"(Slugs {row['slugs_quoted_seconds']} s, {row['slugs_quote_source']})")
    if "slugs" in row:
        parts.append(f"slugs {row['slugs']['status']} {row['slugs'].get('seconds')} s, ours/slugs {row['ours_over_slugs']}")
    return "  ".join(parts)


VAULT_SIZES = (20, 40, 60, 100)
VAULT_RESULTS = ROOT / "benchmarks" / "results" / "gr1_vault.json"


def vault_rows(sizes: tuple[int, ...], timeout: float, forms: tuple[str, ...] = ("true", "false")) -> list[dict[str, Any]]:
    """The vault in process, the world form (``world.py``, the default) against the sets over
    (world, action) (``--opt world=false``) in the same command: CPU and wall seconds of each run
    (realizability, the strategy and its automaton's size; the plan), the phases, the answer."""
    rows = []
    for n in sizes:
        spec = to_gr1(load_file(ROOT / "examples" / "vault.adl", {"N": n}))
        for world in forms:
            cpu = time.process_time()
            row = ours(spec, timeout, {"world": world})
            row.update(n=n, world=world, cpu_seconds=round(time.process_time() - cpu, 3))
            rows.append(row)
            print(f"vault {n} world={world}: {row['status']}, {row['seconds']} s wall, "
                  f"{row['cpu_seconds']} s CPU, phases {row['phases']}", flush=True)
    return rows


NAVIGATION = ROOT / "examples" / "dynamic_navigation.adl"
NAVIGATION_RESULTS = ROOT / "benchmarks" / "results" / "gr1_navigation.json"


def navigation_rows(runs: int, timeout: float) -> list[dict[str, Any]]:
    """Dynamic navigation in process, ``runs`` times (the first loads nothing more than the others:
    CUDD is loaded by the caller's warm-up): CPU seconds by ``time.process_time()``, wall, phases."""
    spec = to_gr1(load_file(NAVIGATION))
    ours(grid_game(4), timeout)                       # warm-up: load CUDD once
    rows = []
    for k in range(runs):
        cpu = time.process_time()
        row = ours(spec, timeout)
        row.update(run=k + 1, cpu_seconds=round(time.process_time() - cpu, 3))
        rows.append(row)
        print(f"dynamic navigation run {k + 1}: {row['status']}, {row['seconds']} s wall, "
              f"{row['cpu_seconds']} s CPU, phases {row['phases']}, {row['cpre_calls']} cpre", flush=True)
    return rows


GRID_RESULTS = ROOT / "benchmarks" / "results" / "gr1_grid.json"
GRID_TARGET = {256: 60.0}   # issue 17: grid N = 256 realizability under 60 s


def grid_rows(sizes: tuple[int, ...], timeout: float) -> list[dict[str, Any]]:
    """The grid game's realizability in process (``realizability_only``: no strategy's targets),
    one run per size after a warm-up that loads CUDD: CPU seconds by ``time.process_time()``
    beside wall (the machine is shared), the phases and the fixpoint's iterations."""
    ours(grid_game(4), timeout)                       # warm-up: load CUDD once
    rows = []
    for n in sizes:
        spec = grid_game(n)
        cpu = time.process_time()
        row = ours(spec, timeout, {"realizability_only": "true"})
        row.update(n=n, cpu_seconds=round(time.process_time() - cpu, 3))
        if n in GRID_TARGET:
            row["target_seconds"] = GRID_TARGET[n]
            row["meets_target_cpu"] = row["status"] == "realizable" and row["cpu_seconds"] <= GRID_TARGET[n]
        rows.append(row)
        print(f"grid {n}: {row['status']}, {row['seconds']} s wall, {row['cpu_seconds']} s CPU, "
              f"{row['cpre_calls']} cpre, phases {row['phases']}"
              + (f", target {GRID_TARGET[n]} s (CPU): {'met' if row['meets_target_cpu'] else 'MISSED'}"
                 if n in GRID_TARGET else ""), flush=True)
    return rows


def vault_markdown(rows: list[dict[str, Any]]) -> str:
    """The vault table: per N, both forms' CPU and wall seconds and their ratio."""
    lines = ["| N | world form: CPU (s) | wall (s) | phases: fixpoint / strategy (s) | strategy states "
             "| sets over (world, action): CPU (s) | wall (s) | CPU ratio |",
             "|---:|---:|---:|---|---:|---:|---:|---:|"]
    by = {(r["n"], r["world"]): r for r in rows}
    for n in sorted({r["n"] for r in rows}):
        w, f = by[(n, "true")], by[(n, "false")]
        ph = w["phases"]
        done = f["status"] == "realizable"
        ratio = f"{f['cpu_seconds'] / w['cpu_seconds']:.1f}" if done else f"> {f['cpu_seconds'] / w['cpu_seconds']:.1f}"
        lines.append(f"| {n} | {w['cpu_seconds']} | {w['seconds']} | {ph.get('fixpoint', 0):.3f} / "
                     f"{ph.get('strategy', 0):.3f} | {w['strategy_states']} | {f['cpu_seconds']} "
                     f"| {f['seconds']}{'' if done else ' (' + f['status'] + ')'} | {ratio} |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    """Run the campaign, print the table, write ``benchmarks/results/gr1.json``."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="small sizes only")
    ap.add_argument("--timeout", type=float, default=120.0, help="seconds per run of ours or Slugs")
    ap.add_argument("--omega-timeout", type=float, default=300.0, help="seconds per omega run")
    ap.add_argument("--out", type=Path, default=RESULTS)
    ap.add_argument("--vault", action="store_true", help="only the vault, N = 20, 40, 60, 100, with and "
                    "without the world form (results in benchmarks/results/gr1_vault.json)")
    ap.add_argument("--navigation", type=int, default=0, metavar="RUNS", help="only dynamic navigation, "
                    "RUNS times in process (results in benchmarks/results/gr1_navigation.json)")
    ap.add_argument("--grid-sizes", default="", metavar="N,N,...", help="only the grid game's "
                    "realizability at these sizes, in process, CPU and wall (results in benchmarks/results/gr1_grid.json)")
    ap.add_argument("--vault-sizes", default="", help="with --vault: the sizes N, comma-separated "
                    f"(default {','.join(map(str, VAULT_SIZES))})")
    ap.add_argument("--world-only", action="store_true", help="with --vault: the world form only, "
                    "printed per run (no table, no results file)")
    args = ap.parse_args(argv)
    if args.navigation:
        rows = navigation_rows(args.navigation, args.timeout)
        meta = {"when": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()), "load_average": os.getloadavg()[0]}
        NAVIGATION_RESULTS.parent.mkdir(parents=True, exist_ok=True)
        NAVIGATION_RESULTS.write_text(json.dumps({"meta": meta, "rows": rows}, indent=1) + "\n", encoding="utf-8")
        return 0
    if args.grid_sizes:
        rows = grid_rows(tuple(int(t) for t in args.grid_sizes.split(",")), args.timeout)
        meta = {"when": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()), "load_average": os.getloadavg()[0]}
        GRID_RESULTS.parent.mkdir(parents=True, exist_ok=True)
        GRID_RESULTS.write_text(json.dumps({"meta": meta, "rows": rows}, indent=1) + "\n", encoding="utf-8")
        return 0
    if args.vault:
        sizes = tuple(int(t) for t in args.vault_sizes.split(",")) if args.vault_sizes else VAULT_SIZES
        rows = vault_rows(sizes, args.timeout, ("true",) if args.world_only else ("true", "false"))
        if args.world_only:
            return 0                                   # printed per run; the table needs both forms
        meta = {"when": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()), "load_average": os.getloadavg()[0]}
        VAULT_RESULTS.parent.mkdir(parents=True, exist_ok=True)
        VAULT_RESULTS.write_text(json.dumps({"meta": meta, "rows": rows}, indent=1) + "\n", encoding="utf-8")
        print(vault_markdown(rows))
        return 0
    print(f"gr1 benchmarks ({'quick' if args.quick else 'full'}), SLUGS={os.environ.get('SLUGS') or 'unset'}")
    rows = campaign(args.quick, args.timeout, args.omega_timeout)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    meta = {"python": platform.python_version(), "machine": platform.machine(), "cpus": os.cpu_count(),
            "when": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()), "quick": args.quick,
            "load_average": os.getloadavg()[0]}
    args.out.write_text(json.dumps({"meta": meta, "rows": rows}, indent=1) + "\n", encoding="utf-8")
    print(f"wrote {args.out}")
    print(markdown(rows))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""Sizes of our controllers beside Slugs': explicit automaton, bisimulation quotient, don't-care merge.

    python -m benchmarks.gr1_sizes                 # every realizable Slugs example, switching, grid, vault, navigation
    python -m benchmarks.gr1_sizes --only grid     # rows whose name contains "grid"
    python -m benchmarks.gr1_sizes --judge         # and every merged machine judged on the formulas
    python -m benchmarks.gr1_sizes --big --only basicEvasion   # basicEvasion's sizes and minimisation too
    python -m benchmarks.gr1_sizes --automaton --only "case 9" --only basicEvasion   # the automaton's share

In this process, per specification: the states of our explicit automaton (valuation and goal,
as Slugs counts), of its Mealy machine's bisimulation quotient, and of the machine after the
don't-care merge (what ``--opt minimize=true`` reports), with the CPU seconds of the two
minimisations; Slugs' ``--explicitStrategy`` states as recorded by the last run of
``benchmarks.slugs_bench`` (``benchmarks/results/gr1_slugs.json``, "-" where Slugs timed out
or was not run). With ``--judge`` each merged machine (of at most ``--judge-limit`` automaton
states: all of them by default) is also judged, with its CPU seconds: by the reference semantics
on the vault and navigation (``tests/mealy_check.machine_wins``), on the formulas elsewhere (``tests/mealy_check.spec_machine_wins``, compiled formulas).

With ``--automaton`` the table is instead the explicit automaton's cost beside the synthesis,
in this process, CPU seconds (``time.process_time``), the least of ``--reps`` runs: the
synthesis (``GR1Backend().synthesize`` and the positional strategy), ``build_automaton``, and
its first run in the process (which imports ``numpy`` for automata of 2,000 states or more),
and the text of its Slugs JSON (``export.slugs_json_text``, what ``strategy_json`` writes);
basicEvasion is among the rows there. The synthesis includes the symbolic search for the
automaton's reachable states and their count (the backend's ``strategy_states``, its phase
``automaton``: its wall seconds are the last column), which ``build_automaton`` reuses.
"""

from __future__ import annotations

import argparse
import json
import re
import time
from pathlib import Path
from typing import Any, Iterator

from .slugs_bench import RESULTS, ROOT, SLUGS_EXAMPLES


def specifications(big: bool = False) -> Iterator[tuple[str, Any, Any]]:
    """(name as in the Slugs table, GR1Spec, the ADLnE model to judge by or None) for each realizable
    problem of that table up to grid 32 and vault 20 (and basicEvasion when ``big``); the vault's
    and navigation's machines are judged by the reference semantics (the vault has up to 43
    inputs, too many for the formula judge's search), the others on the formulas."""
    from adlne.load import load_file
    from adlne.slugs import read_slugs_file
    from adlne.translate_gr1 import to_gr1

    from .gr1_families import grid_game

    readme = SLUGS_EXAMPLES / "README.md"
    if readme.is_file():
        for f, answer in re.findall(r"^\| `([^`]+)` \| (\w+) \|", readme.read_text(encoding="utf-8"), re.M):
            if answer == "realizable":
                yield Path(f).stem, read_slugs_file(SLUGS_EXAMPLES / f), None
    for k in range(1, 10):              # judged on the formulas (case 9's product: minutes by the reference semantics)
        yield f"case {k}", to_gr1(load_file(ROOT / "examples" / "switching" / f"case{k}.adl")), None
    for n in (16, 32):
        yield f"grid {n}", grid_game(n), None
    for n in (5, 10, 20):
        model = load_file(ROOT / "examples" / "vault.adl", {"N": n})
        yield f"vault {n}", to_gr1(model), model
    model = load_file(ROOT / "examples" / "dynamic_navigation.adl")
    yield "dynamic navigation", to_gr1(model), model
    evasion = SLUGS_EXAMPLES / "EvasionOnGrid" / "basicEvasion.structuredslugs"
    if big and evasion.is_file():
        yield "basicEvasion", read_slugs_file(evasion), None


def measure(spec: Any, judge_limit: int, model: Any = None) -> dict[str, Any]:
    """Our three sizes, the minimisations' CPU seconds, and the judge's verdict: by the reference
    semantics on an ADLnE ``model`` (``tests/mealy_check.machine_wins``), else on the formulas."""
    from planners.backends.gr1 import GR1Backend, build_automaton
    from planners.backends.gr1.minimize import bisimulation_quotient, mealy_machine, minimize

    strategy = GR1Backend().synthesize(spec)
    aut = build_automaton(strategy, max_states=1_000_000)
    enc = strategy.game.enc
    outs = tuple(v.name for v in enc.outputs)
    machine = mealy_machine(aut, tuple(v.name for v in enc.inputs), outs, outs)
    t = time.process_time()
    quotient = bisimulation_quotient(machine)
    t_quotient = time.process_time() - t
    t = time.process_time()
    merged = minimize(machine)
    t_merged = time.process_time() - t
    row = {"automaton": len(aut.nodes), "bisimulation": quotient.states, "merged": merged.states,
           "bisimulation_cpu": round(t_quotient, 3), "merge_cpu": round(t_merged, 3)}
    if judge_limit and len(aut.nodes) <= judge_limit:
        from tests.mealy_check import choice_of, machine_wins, spec_machine_wins
        t = time.process_time()
        if model is not None:
            verdict = machine_wins(model, merged, choice_of(strategy)) or "wins (reference semantics)"
        else:
            verdict = spec_machine_wins(spec, merged) or "wins"
        row["judge"] = f"{verdict} ({time.process_time() - t:.2f} s)"
    return row


def automaton_cost(spec: Any, reps: int) -> dict[str, Any]:
    """CPU seconds of the synthesis and of ``build_automaton`` (least of ``reps``; and the first run)."""
    from planners.backends.gr1 import GR1Backend, build_automaton
    from planners.backends.gr1.export import slugs_json_text

    synthesis, building, counting, writing, first, states = [], [], [], [], None, 0
    for _ in range(reps):
        t = time.process_time()
        strategy = GR1Backend().synthesize(spec)
        strategy.steps
        t1 = time.process_time()
        aut = build_automaton(strategy, max_states=10_000_000)
        t2 = time.process_time()
        slugs_json_text(aut)
        writing.append(time.process_time() - t2)
        states = len(aut.nodes)
        synthesis.append(t1 - t)
        building.append(t2 - t1)
        counting.append(strategy.stats.seconds.get("automaton", 0.0))
        first = t2 - t1 if first is None else first
    return {"synthesis": min(synthesis), "automaton": min(building), "first": first, "states": states,
            "counted": min(counting), "json": min(writing)}


def automaton_table(args: Any) -> int:
    """The ``--automaton`` table."""
    print("| problem | synthesis CPU (s) | automaton CPU (s) | share | first in process (s) | states "
          "| of the synthesis: the reachable states' search and count (s, wall) | its Slugs JSON text CPU (s) |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|")
    for name, spec, _ in specifications(big=True):
        if args.only and not any(o in name for o in args.only):
            continue
        r = automaton_cost(spec, args.reps)
        print(f"| {name} | {r['synthesis']:.3f} | {r['automaton']:.3f} | {100 * r['automaton'] / r['synthesis']:.1f}% "
              f"| {r['first']:.3f} | {r['states']} | {r['counted']:.3f} | {r['json']:.3f} |", flush=True)
    return 0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", action="append", default=[], help="rows whose name contains this (repeatable)")
    ap.add_argument("--judge", action="store_true", help="check each small merged machine on the formulas")
    ap.add_argument("--judge-limit", type=int, default=1_000_000)
    ap.add_argument("--automaton", action="store_true", help="the explicit automaton's CPU beside the synthesis")
    ap.add_argument("--big", action="store_true", help="basicEvasion among the sizes' rows too (minutes)")
    ap.add_argument("--reps", type=int, default=3, help="with --automaton: runs per problem (the least is shown)")
    args = ap.parse_args(argv)
    if args.automaton:
        return automaton_table(args)
    slugs: dict[str, Any] = {}
    if RESULTS.is_file():
        for r in json.loads(RESULTS.read_text(encoding="utf-8")).get("rows", []):
            slugs[r["name"]] = (r.get("slugs_strategy") or {}).get("strategy_states")
    print("| problem | automaton | bisimulation | merged | Slugs | merged / Slugs | CPU quotient / merge (s) | judge |")
    print("|---|---:|---:|---:|---:|---:|---:|---|")
    for name, spec, model in specifications(big=args.big):
        if args.only and not any(o in name for o in args.only):
            continue
        r = measure(spec, args.judge_limit if args.judge else 0, model)
        theirs = slugs.get(name)
        ratio = f"{r['merged'] / theirs:.2f}" if theirs else "-"
        print(f"| {name} | {r['automaton']} | {r['bisimulation']} | {r['merged']} | {theirs or '-'} | {ratio} "
              f"| {r['bisimulation_cpu']} / {r['merge_cpu']} | {r.get('judge', '-')} |", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

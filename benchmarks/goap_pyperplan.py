"""Worker: run pyperplan's A* on one ``GroundTask`` (JSON on stdin) and print counters as JSON.

Run by ``goap_bench`` in a fresh interpreter with ``PYTHONHASHSEED=0`` (pyperplan's sets of
strings order its tie-breaking). Negative preconditions and goals are compiled into complement
facts ``not-p`` kept up to date by every operator, as ``adlne.grounding.pddl.to_pddl`` prints
them; the task is built directly, so pyperplan's grounder prunes nothing and both planners
search the same state space. Expansions are counted through ``Task.goal_reached``, which
pyperplan's ``astar_search`` calls once per expansion; past the deadline the count so far is
reported.
"""

from __future__ import annotations

import json
import sys
import time

from pyperplan.heuristics.blind import BlindHeuristic
from pyperplan.heuristics.lm_cut import LmCutHeuristic
from pyperplan.heuristics.relaxation import hAddHeuristic, hFFHeuristic, hMaxHeuristic
from pyperplan.search import astar_search
from pyperplan.task import Operator, Task

HEURISTICS = {"blind": BlindHeuristic, "hmax": hMaxHeuristic, "lmcut": LmCutHeuristic,
              "hadd": hAddHeuristic, "hff": hFFHeuristic}


class _Deadline(Exception):
    pass


def pyperplan_task(data: dict) -> Task:
    """The STRIPS task of a ``goap_tasks.to_json`` object, negative conditions compiled away."""
    atoms = data["atoms"]
    negated = set(data["goal_neg"])
    for _, _, pre_neg, _, _, _ in data["operators"]:
        negated |= set(pre_neg)
    comp = {a: f"not-{atoms[a]}" for a in negated}
    ops = []
    for name, pre_pos, pre_neg, add, delete, _ in data["operators"]:
        pre = [atoms[a] for a in pre_pos] + [comp[a] for a in pre_neg]
        adds = [atoms[a] for a in add] + [comp[a] for a in delete if a in comp]
        dels = [atoms[a] for a in delete] + [comp[a] for a in add if a in comp]
        ops.append(Operator(name, pre, adds, dels))
    init = {atoms[a] for a in data["initial"]} | {c for a, c in comp.items() if a not in set(data["initial"])}
    goal = {atoms[a] for a in data["goal_pos"]} | {comp[a] for a in data["goal_neg"]}
    facts = set(atoms) | set(comp.values())
    return Task(data["name"], facts, frozenset(init), frozenset(goal), ops)


def run(data: dict, heuristic: str, timeout: float) -> dict:
    """pyperplan A* with ``heuristic``; counters, the plan length and the search seconds."""
    task = pyperplan_task(data)
    h = HEURISTICS[heuristic](task)
    expansions = 0
    goals = task.goals
    deadline = time.perf_counter() + timeout

    def goal_reached(state):
        nonlocal expansions
        expansions += 1
        if not expansions & 15 and time.perf_counter() > deadline:
            raise _Deadline
        return goals <= state

    task.goal_reached = goal_reached  # type: ignore[method-assign]
    t0 = time.perf_counter()
    try:
        plan = astar_search(task, h)
        status = "plan" if plan is not None else "no_plan"
    except _Deadline:
        plan, status = None, "timeout"
    seconds = time.perf_counter() - t0
    return {"status": status, "length": None if plan is None else len(plan),
            "expansions": expansions, "seconds": seconds}


def main() -> None:
    """Read ``{"task": ..., "heuristic": ..., "timeout": ...}`` and print the counters."""
    req = json.load(sys.stdin)
    json.dump(run(req["task"], req["heuristic"], req["timeout"]), sys.stdout)


if __name__ == "__main__":
    main()

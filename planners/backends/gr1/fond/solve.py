"""The gr1 backend's FOND route: a FOND PDDL problem solved by the exact explicit-state search.

A model read from a PDDL pair whose actions have several outcomes (``oneof``) and which is a
FOND task of literals (``adlne.fond.model``) is solved here instead of as a BDD game:
strong-cyclic by default (every ``oneof`` fair, Cimatti, Pistore, Roveri & Traverso 2003),
``solution=strong`` for strong (acyclic, adversarial) policies. ``realizable`` comes with a
policy (its size in ``details``; ``policy=FILE`` writes it), ``unrealizable`` only when the
initial state is outside the exact fixpoint of the explored graph (``explicit``), ``timeout``
otherwise (raised as ``TimeLimitExceeded`` for ``run_checked``).
"""

from __future__ import annotations

import logging
import time
from dataclasses import replace
from typing import TYPE_CHECKING, Any, Mapping

from adlne.errors import TimeLimitExceeded, TooLargeError, UnsupportedError
from adlne.limits import Deadline
from adlne.model import Model
from planners.base import Result, Status

if TYPE_CHECKING:   # the engine (numpy arrays, numba kernels) is imported when a FOND task is solved, not when
    # ``fond_route`` sends a game to the BDDs (every ADLnE model that gr1 solves asks it)
    from .compiled import Compiled
    from .explicit import ExplicitSearch, Refutation, Solution

log = logging.getLogger(__name__)

SOLUTIONS = ("strong-cyclic", "strong")
BLIND_STATES = 15_000
BLIND_SECONDS = 1.5
HEURISTIC_SHARE = 0.6
MAX_STATES = 1_000_000
ENGINE = "explicit-state AND/OR search with the exact strong / strong-cyclic fixpoint (gr1.fond)"


def is_fond_pddl(model: Model) -> bool:
    """A model read from PDDL (its problem file is ``.pddl``) with a non-deterministic action."""
    return model.file.endswith(".pddl") and any(len(a.outcomes) > 1 for a in model.actions)


def fond_route(model: Model, solution: str = "strong-cyclic") -> bool:
    """True when the FOND engine takes ``model`` (a FOND PDDL problem that is a task of literals).

    A FOND PDDL problem that is not a task of literals (conditional effects, say) is left to the
    BDD game, read by ``game_reading``: exact for strong policies (adversarial outcomes) and for
    strong-cyclic ones (fair outcomes, the fair predecessor of ``planners.backends.gr1.fair``).
    """
    if not is_fond_pddl(model):
        return False
    from adlne.fond.model import fond_task
    try:
        fond_task(model)
    except UnsupportedError as exc:
        log.info("%s: solved as a game, not by the FOND engine: %s", model.file, exc)
        return False
    return True


def game_reading(model: Model, solution: str) -> Model:
    """A FOND PDDL problem the engine left to the game: its ``oneof`` outcomes fair for
    strong-cyclic policies, adversarial for strong ones (whatever the reader marked)."""
    if not is_fond_pddl(model):
        return model
    if solution == "strong-cyclic":
        from adlne.pddl.fairness import with_outcome_fairness
        return with_outcome_fairness(model)
    return replace(model, actions=tuple(replace(a, fair=False) if a.fair else a for a in model.actions))


def _search(compiled: Compiled, deadline: Deadline,
            strong: bool) -> tuple[ExplicitSearch, Solution | Refutation] | None:
    """A small portfolio of the same exact fixpoint, in three phases.

    First the whole reachable graph when it is tiny (``BLIND_STATES`` within ``BLIND_SECONDS``);
    then the heuristic search (LAO*-style, FF) for ``HEURISTIC_SHARE`` of the time left; then,
    when that gave no answer, the whole reachable graph again with the rest of the time (up to
    ``MAX_STATES``). Each phase is exact on its own; the heuristic phase runs to the end when
    there is no time limit. None: the last phase gave up (more than ``MAX_STATES`` states), no proof.
    """
    from .explicit import ExplicitSearch
    first = _blind(compiled, deadline, strong, BLIND_STATES, deadline.within(BLIND_SECONDS))
    if first is not None:
        return first
    left = deadline.remaining()
    search = ExplicitSearch(compiled, deadline, strong=strong)
    if left is None:
        return search, search.run()
    budget = deadline.within(HEURISTIC_SHARE * left)
    search.deadline = budget
    try:
        found = search.run()
    except TimeLimitExceeded:
        deadline.check("FOND search (heuristic phase)")
    else:
        return search, found
    return _blind(compiled, deadline, strong, MAX_STATES, deadline)


def _blind(compiled: Compiled, deadline: Deadline, strong: bool, limit: int,
           budget: Deadline) -> tuple[ExplicitSearch, Solution | Refutation] | None:
    """The exact fixpoint on the whole reachable graph, or None past ``limit`` states or ``budget``."""
    from .explicit import ExplicitSearch
    blind = ExplicitSearch(compiled, deadline, strong=strong, blind=True)
    try:
        found = blind.explore(limit, budget)
    except TimeLimitExceeded:
        deadline.check("FOND search (exploring every reachable state)")
        return None
    return None if found is None else (blind, found)


def solve_fond(model: Model, options: Mapping[str, Any], deadline: Deadline, backend: str = "gr1") -> Result:
    """Search a policy of the kind ``options['solution']`` asks for; write it to ``options['policy']``."""
    from adlne.fond.model import fond_task

    from .compiled import Compiled
    from .explicit import Solution
    from .policy import policy_states, write_policy
    start = time.perf_counter()
    solution = options.get("solution", "strong-cyclic")
    strong = solution == "strong"
    task = fond_task(model, adversarial=strong, fair_outcomes=not strong)
    deadline.check("grounding the FOND task")
    compiled = Compiled(task)
    compiled.remaining = deadline.remaining    # no first compilation of the kernel past the limit
    searched = _search(compiled, deadline, strong)
    if searched is None:    # gave up before the time limit, without a proof either way: unknown
        return Result(Status.UNKNOWN, backend, seconds=time.perf_counter() - start, file=model.file,
                      details={"engine": ENGINE, "solution": solution, "atoms": len(task.atoms),
                               "operators": len(task.operators),
                               "reason": f"no answer: the heuristic search ran out of its share of the time and "
                                         f"the reachable graph has more than {MAX_STATES} states"})
    search, found = searched
    details: dict[str, Any] = {"engine": ENGINE, "solution": solution, "atoms": len(task.atoms),
                               "operators": len(task.operators), "search": found.stats.as_dict(),
                               "phase": "blind" if search.blind else "heuristic"}
    if not isinstance(found, Solution):
        details["reason"] = f"no {solution} policy exists: {found.reason}"
        return Result(Status.UNREALIZABLE, backend, seconds=time.perf_counter() - start, details=details,
                      file=model.file)
    details["policy_nodes"] = len(found.policy)
    try:
        rules = policy_states(search, found, deadline)
    except TooLargeError as exc:
        details["policy_size"] = None
        details["policy_note"] = str(exc)
        rules = None
    else:
        details["policy_size"] = len(rules)
        if options.get("policy"):
            write_policy(options["policy"], compiled, rules, model, solution)
            details["policy_file"] = options["policy"]
    if strong:
        details["longest_run"] = found.depth
    return Result(Status.REALIZABLE, backend, seconds=time.perf_counter() - start, details=details,
                  file=model.file)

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
from typing import Any, Mapping

from adlne.errors import TooLargeError, UnsupportedError
from adlne.fond.model import fond_task
from adlne.limits import Deadline
from adlne.model import Model
from planners.base import Result, Status

from .compiled import Compiled
from .explicit import ExplicitSearch, Solution
from .policy import policy_states, write_policy

log = logging.getLogger(__name__)

SOLUTIONS = ("strong-cyclic", "strong")
ENGINE = "explicit-state AND/OR search with the exact strong / strong-cyclic fixpoint (gr1.fond)"


def is_fond_pddl(model: Model) -> bool:
    """A model read from PDDL (its problem file is ``.pddl``) with a non-deterministic action."""
    return model.file.endswith(".pddl") and any(len(a.outcomes) > 1 for a in model.actions)


def fond_route(model: Model) -> bool:
    """True when the FOND engine takes ``model``: a FOND PDDL problem that is a task of literals."""
    if not is_fond_pddl(model):
        return False
    try:
        fond_task(model)
    except UnsupportedError as exc:
        log.info("%s: solved as a game, not by the FOND engine: %s", model.file, exc)
        return False
    return True


def solve_fond(model: Model, options: Mapping[str, Any], deadline: Deadline, backend: str = "gr1") -> Result:
    """Search a policy of the kind ``options['solution']`` asks for; write it to ``options['policy']``."""
    start = time.perf_counter()
    solution = options.get("solution", "strong-cyclic")
    strong = solution == "strong"
    task = fond_task(model, adversarial=strong, fair_outcomes=not strong)
    deadline.check("grounding the FOND task")
    compiled = Compiled(task)
    search = ExplicitSearch(compiled, deadline, strong=strong)
    found = search.run()
    details: dict[str, Any] = {"engine": ENGINE, "solution": solution, "atoms": len(task.atoms),
                               "operators": len(task.operators), "search": found.stats.as_dict()}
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

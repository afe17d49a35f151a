"""Which explanation a problem gets, and the backend that explains games.

A deterministic problem with one Goal and one ``SYS`` tag (nothing but the system changes the
world) is a planning problem: its explanation is the no-plan one (``noplan``). Everything else
(an environment, non-deterministic outcomes, several Goals, a Slugs file) is a game: its
explanation comes from a backend in the ``ExplainingBackend`` role, found through the registry
(never imported by name), and carries the assumption checks of that backend as warnings.
"""

from __future__ import annotations

import logging
from dataclasses import replace
from typing import TYPE_CHECKING, Any, Mapping

from adlne.errors import BackendError, PlannersError, TimeLimitExceeded, UnsupportedError
from adlne.limits import Deadline
from planners.base import Backend, ExplainingBackend, Explanation, Status
from planners.inputs import Problem

if TYPE_CHECKING:
    from adlne.model import Model

log = logging.getLogger(__name__)


def is_classical(model: Model) -> bool:
    """A planning problem: no environment, one Goal, at most one ``SYS`` tag with actions."""
    return not model.has_environment and len(model.goals) == 1 and len(model.sys_tags) <= 1


def explaining_backend(name: str | None = None) -> Backend | None:
    """The backend called ``name`` (it must explain), or the first installed one that explains."""
    from planners.registry import get, registered

    if name is not None:
        backend = get(name)
        if not isinstance(backend, ExplainingBackend):
            raise PlannersError(f"backend {name!r} does not explain unrealizable games "
                                "(it has no explain method)")
        return backend
    for reg in registered().values():
        try:
            backend = reg.load()
        except Exception as exc:  # a broken plugin must not stop the others
            log.warning("backend %s cannot be loaded: %s", reg.name, exc)
            continue
        if isinstance(backend, ExplainingBackend):
            return backend
    return None


def explain(problem: Problem, deadline: Deadline, cores: int = 1, backend: str | None = None,
            options: Mapping[str, Any] | None = None, checks: bool = True) -> Explanation:
    """The explanation of one loaded problem, under ``deadline`` (the command's one limit)."""
    model = problem.model
    if model is not None and is_classical(model) and backend is None:
        from .noplan import explain_no_plan

        try:
            return replace(explain_no_plan(model, deadline, max_cores=max(cores, 1) if cores > 1 else 20),
                           file=problem.file)
        except UnsupportedError as exc:
            return Explanation(Status.UNSUPPORTED, problem.file, details={"reason": str(exc)})
        except TimeLimitExceeded as exc:
            return Explanation(Status.TIMEOUT, problem.file, details={"reason": str(exc)})
    chosen = explaining_backend(backend)
    if chosen is None:
        return Explanation(Status.UNSUPPORTED, problem.file,
                           details={"reason": "no installed backend explains games (the ExplainingBackend role)"})
    target = model if model is not None else problem.spec
    result = chosen.explain(target, options, deadline, cores)  # type: ignore[attr-defined]
    result = replace(result, file=problem.file, details={**result.details, "backend": chosen.name})
    if checks and result.status in (Status.REALIZABLE, Status.UNREALIZABLE):
        try:
            found = chosen.check_assumptions(target, options, deadline)  # type: ignore[attr-defined]
        except TimeLimitExceeded:
            result = replace(result, details={**result.details,
                                              "assumption_checks": "not finished within the time limit"})
        except (UnsupportedError, BackendError) as exc:
            result = replace(result, details={**result.details, "assumption_checks": f"not run: {exc}"})
        else:
            result = replace(result, warnings=tuple(found))
    return result

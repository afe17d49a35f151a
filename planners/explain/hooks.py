"""The small entries that ``planners check``, ``planners solve`` and ``planners compare`` call.

- ``assumption_warnings``: the well-separation and vacuity findings of a problem with
  environment assumptions, from the backend that explains games, within a time budget;
- ``finding_text``: one finding as compiler-style text (``FILE:LINE:COL: warning: ...``);
- ``explain_for_compare``: the explanation ``compare`` prints under its table when a game is
  unrealizable or the backends disagree (a worker body: a top-level function).
"""

from __future__ import annotations

import logging
from typing import TYPE_CHECKING, Any, Mapping

from adlne.errors import PlannersError, TimeLimitExceeded
from adlne.gr1spec import GR1Spec
from adlne.limits import Deadline
from planners.base import Backend, ExplainingBackend, Finding, Obligation
from planners.bounded import bounded

if TYPE_CHECKING:
    from adlne.model import Model

log = logging.getLogger(__name__)

#: How long ``check`` spends on the assumption checks of one file.
CHECK_SECONDS = 10.0
#: ``solve`` gives them twice the answer's time, at least 1 s, at most ``CHECK_SECONDS``: warnings
#: must not cost a multiple of the answer (the vault's 1.5 s answer at N = 40 waited 10 s for them).
SOLVE_CHECK_FACTOR, SOLVE_CHECK_MIN = 2.0, 1.0


def solve_check_seconds(answer_seconds: float) -> float:
    """The budget of the assumption checks that follow an answer found in ``answer_seconds``."""
    return min(CHECK_SECONDS, max(SOLVE_CHECK_MIN, SOLVE_CHECK_FACTOR * answer_seconds))


def has_assumptions(problem: Model | GR1Spec) -> bool:
    """True when the environment has assumptions of its own to break (ENV tags, inputs, Assume, Fairness)."""
    if isinstance(problem, GR1Spec):
        return bool(problem.env_trans or problem.env_liveness)
    return bool(problem.env_tags or problem.inputs or problem.assumptions or problem.fairness)


def assumption_warnings(problem: Model | GR1Spec, deadline: Deadline | None = None,
                        backend: Backend | None = None,
                        options: Mapping[str, Any] | None = None) -> tuple[tuple[Finding, ...], str]:
    """The findings, and a note when they could not be computed (no backend, the time budget)."""
    if not has_assumptions(problem):
        return (), ""
    if backend is None:
        from .route import explaining_backend
        try:
            backend = explaining_backend()
        except PlannersError as exc:
            return (), f"assumption checks not run: {exc}"
    if backend is None or not isinstance(backend, ExplainingBackend):
        return (), ""
    limit = deadline if deadline is not None else Deadline(CHECK_SECONDS)
    try:  # forked: a CUDD call that overruns the budget is stopped with its worker, the answer stands
        found = bounded(_check, (backend, problem, options, limit), limit, "assumption checks")
        return tuple(found), ""
    except TimeLimitExceeded:
        return (), f"assumption checks (well-separation, vacuity) not finished within {limit.seconds:.3g} s"
    except MemoryError:
        return (), "assumption checks (well-separation, vacuity) ran out of memory"
    except PlannersError as exc:
        return (), f"assumption checks not run: {exc}"


def _check(backend: Any, problem: Model | GR1Spec, options: Mapping[str, Any] | None,
           limit: Deadline) -> list[Finding]:
    """In ``bounded``'s worker: the backend's findings."""
    return list(backend.check_assumptions(problem, options, limit))


def finding_text(f: Finding) -> str:
    """``FILE:LINE:COL: warning: MESSAGE`` and the play, indented."""
    from .render import finding_lines

    return "\n".join(finding_lines(f))


def explain_for_compare(model: Model, timeout: float | None, progress: Any = None) -> dict[str, Any]:
    """The explanation of ``model`` as JSON (``compare`` runs this in a worker, under its limits)."""
    from planners.inputs import Problem

    from .route import explain

    return explain(Problem(model.file, model=model), Deadline(timeout), checks=False).to_json()


_HEADINGS = {"unrealizable": "Why there is no strategy (planners explain): a minimal unrealizable core",
             "no_plan": "Why there is no plan (planners explain): minimal sets of Goal conjuncts no reachable "
                        "state satisfies"}


def render_for_compare(data: Mapping[str, Any]) -> list[str]:
    """The lines ``compare`` prints under its table (from ``explain_for_compare``'s JSON)."""
    from .render import cores_lines

    status = data.get("status")
    if status in ("plan", "realizable"):
        return [f"planners explain: {status}: a plan or strategy exists"]
    if status not in _HEADINGS:
        reason = (data.get("details") or {}).get("reason", "")
        return [f"planners explain: {status}" + (f": {reason}" if reason else "")]
    cores = [[Obligation(file=data["file"], **o) for o in core] for core in data.get("cores") or []]
    return [_HEADINGS[status]] + cores_lines(cores, lambda k, _core: f"  set {k}:", source=False) + \
        list(data.get("story") or [])

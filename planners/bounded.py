"""Run one in-process stage in a forked worker, so that a C call that cannot be interrupted still ends at the limit."""

from __future__ import annotations

from typing import Any, Callable

from adlne.errors import BackendError, PlannersError, TimeLimitExceeded, UnsupportedError
from adlne.limits import Deadline

from .runner import Failure, Task, run_tasks


def bounded(fn: Callable[..., Any], args: tuple[Any, ...], deadline: Deadline, phase: str) -> Any:
    """``fn(*args)`` in a forked worker stopped at ``deadline``: a stage that takes no ``Deadline``.

    The worker is forked, so ``args`` (a strategy and its BDD manager) are inherited, not pickled.
    Our errors come back as what they are (an ``UnsupportedError`` stays one); a worker stopped at
    the limit is ``TimeLimitExceeded``, one out of memory ``MemoryError``.
    """
    seconds = deadline.remaining() if deadline.limited else None
    if seconds == 0:
        raise TimeLimitExceeded(deadline.seconds or 0.0, phase)
    task = Task(phase, _guarded, (fn, args), seconds)
    outcome = run_tasks([task], start_method="fork")[task.key]
    if outcome.failure is Failure.TIMEOUT:
        raise TimeLimitExceeded(deadline.seconds or 0.0, phase)
    if outcome.failure is Failure.MEMORY:
        raise MemoryError(outcome.cause)
    if not outcome.ok:
        raise BackendError(f"{phase}: {outcome.reason.splitlines()[0]}")
    kind, value = outcome.value
    if kind == "value":
        return value
    raise (UnsupportedError if kind == "unsupported" else PlannersError)(value)


def _guarded(fn: Callable[..., Any], args: tuple[Any, ...], progress: Callable[..., None]) -> tuple[str, Any]:
    """In the worker of ``bounded``: ``("value", v)``, or the kind and message of our error."""
    try:
        return "value", fn(*args)
    except UnsupportedError as exc:
        return "unsupported", str(exc)
    except PlannersError as exc:
        return "error", str(exc)

"""``planners solve FILE...``: each input loaded and solved in its own worker, one record per input.

Each input runs in a worker process (``planners.runner``) under the command's limits: its
``Deadline`` starts when the input's turn starts (for the first input, when the command
started) and covers loading, grounding, encoding and search; the worker is stopped shortly
after the limit, so an answer arrives within the limit plus one second even when a C call
(CUDD, z3) cannot be interrupted. A missing file or a load error is a record too (status
``error`` with the file, line, column and message), and the other inputs still run.

When a core is idle (``idle_core``), the assumption checks of a game (issue 14's well-separation
and vacuity warnings) start in a worker of their own as soon as the input is loaded, beside its
synthesis (``planners.runner.Background``), and cost no wall time up to the answer's own; on a
busy machine they run after the answer (in a forked worker, ``planners.explain.hooks``).
They are read only when the answer is decided, and get as long after it as they would have had
running after it (``solve_check_seconds``); an undecided answer stops them unread.
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence

from adlne.errors import Diagnostic, LoadError, OptionError, PlannersError, TimeLimitExceeded
from adlne.limits import Deadline
from adlne.pos import Pos

from .base import ExplainingBackend, Result, SpecBackend, Status, solve
from .exitcodes import ExitCode, of_status
from .inputs import Problem, load_problem, reader_options
from .runner import Background, Event, Failure, Outcome, Task, run_tasks

KILL_GRACE = 0.5
"""Seconds past ``--timeout`` before a worker that has not answered is stopped."""


@dataclass(frozen=True)
class Limits:
    """The limits of one ``planners solve`` command (None: none)."""

    timeout: float | None = None
    memory_mb: int | None = None

    def __post_init__(self) -> None:
        if self.timeout is not None and not self.timeout > 0:
            raise ValueError(f"--timeout must be a positive number of seconds, not {self.timeout:g}")


def input_error(group: tuple[str, ...], backend: str, diagnostics: Sequence[Diagnostic],
                seconds: float = 0.0) -> Result:
    """The record of an input that cannot be read: status ``error`` with its first place and message."""
    first = diagnostics[0]
    details = {"reason": first.message, "input_error": True, "line": first.pos.line,
               "column": first.pos.col,
               "diagnostics": [{"severity": d.severity, "message": d.message, "file": d.pos.file,
                                "line": d.pos.line, "column": d.pos.col, "expected": d.expected}
                               for d in diagnostics]}
    return Result(Status.ERROR, backend, seconds=seconds, details=details, file=group[-1])


def exit_code(result: Result) -> ExitCode:
    """The exit code of one record (an unreadable input is an input error, not a backend error)."""
    if result.status is Status.ERROR and result.details.get("input_error"):
        return ExitCode.INPUT_ERROR
    return of_status(result.status)


def solve_problem(backend: Any, loaded: Problem, options: Mapping[str, str], deadline: Deadline) -> Result:
    """One backend on one loaded problem: a model, or a Slugs specification for a ``SpecBackend``."""
    if loaded.model is not None:
        return solve(backend, loaded.model, options, deadline)
    if not isinstance(backend, SpecBackend):
        return Result(Status.UNSUPPORTED, backend.name, file=loaded.file, details={
            "reason": "this backend plans on ADLnE models; the file is a GR(1) specification"})
    return backend.solve_spec(loaded.spec, options, deadline, file=loaded.file)


def default_backend(loaded: Problem) -> str:
    """``goap`` for a classical problem, ``gr1`` for a game (environment, outcomes, several Goals)."""
    m = loaded.model
    if m is None or m.has_environment or len(m.goals) > 1 or len(m.sys_tags) > 1 \
            or any(len(a.outcomes) > 1 for a in m.actions):
        return "gr1"
    return "goap"


def solve_input(group: tuple[str, ...], backend: Any, options: Mapping[str, str],
                defines: Mapping[str, int], deadline: Deadline) -> dict[str, Any]:
    """Load and solve one input under ``deadline`` (``backend`` None: the default for the input).

    The payload: the record as JSON, the loader's and the assumption checks' warnings, and the
    IPC plan file's text when there is a plan.
    """
    start = time.perf_counter()
    name = backend.name if backend is not None else "default"
    try:
        reader, options = reader_options(group, options)      # --opt fairness=... for PDDL (docs/fair.md)
        loaded = load_problem(group, defines, pddl_options=reader, deadline=deadline)
    except OptionError as exc:
        return {"result": Result(Status.ERROR, name, file=group[-1], details={
            "reason": str(exc), "input_error": True, "diagnostics": []}).to_json(), "warnings": []}
    except LoadError as exc:
        return {"result": input_error(group, name, exc.diagnostics, time.perf_counter() - start).to_json(),
                "warnings": []}
    except TimeLimitExceeded as exc:
        return {"result": Result(Status.TIMEOUT, name, seconds=time.perf_counter() - start,
                                 details={"reason": str(exc)}, file=group[-1]).to_json(),
                "warnings": []}
    if backend is None:
        from .registry import get

        backend = get(default_backend(loaded))
    warnings = [d.format() for d in loaded.model.warnings] if loaded.model is not None else []
    checks = start_checks(backend, loaded, options, deadline)
    try:
        try:
            result = solve_problem(backend, loaded, options, deadline)
        except OptionError as exc:   # options checked here when the backend was chosen per input
            return {"result": Result(Status.ERROR, backend.name, file=group[-1], details={
                "reason": str(exc), "input_error": True, "diagnostics": []}).to_json(), "warnings": []}
        result, found = assumption_findings(backend, loaded, options, deadline, result, checks)
    finally:
        if checks is not None:
            checks.stop()
            if hasattr(backend, "after_fixpoint"):
                backend.after_fixpoint(None)   # a synthesis that never reached its fixpoint leaves none behind
    warnings += found
    result, plan_text = with_pddl_plan(result, loaded)
    if warnings:
        result = replace(result, details={**result.details, "warnings": warnings})
    return {"result": result.to_json(), "warnings": warnings, "plan_text": plan_text}


def with_pddl_plan(result: Result, loaded: Problem) -> tuple[Result, str | None]:
    """The plan under its PDDL names (``details.pddl_plan``, for a PDDL problem) and its IPC plan file."""
    if result.plan is None or loaded.model is None:
        return result, None
    from adlne.pddl.planfile import display_name, plan_text

    model = loaded.model
    if any(a.source_name for a in model.actions):
        names = [display_name(model, a) for a in result.plan]
        result = replace(result, details={**result.details, "pddl_plan": names})
    return result, plan_text(model, result.plan, result.cost)


class Checks:
    """The assumption checks of one input, in a worker beside its synthesis (``start_checks``)."""

    def __init__(self, backend: Any, problem: Any, options: Mapping[str, str], deadline: Deadline):
        self.args = (backend, problem, dict(options), deadline)
        self.started = 0.0
        self.job: Background | None = None

    def start(self) -> None:
        """Fork the checks' worker (once), when a core is idle and time is left."""
        if self.job is None and not self.args[3].expired() and idle_core():
            self.started = time.perf_counter()
            self.job = Background(Task("assumption checks", _checks_body, self.args))

    def restart(self, sifted: bool) -> None:
        """At the synthesis' fixpoint (``after_fixpoint``): when it sifted, the checks started from
        the static order start again, forked from the synthesis with the order it found."""
        if sifted and self.job is not None:
            self.job.stop()
            self.job = None
            self.start()

    @property
    def running(self) -> bool:
        """True once ``start`` forked the worker."""
        return self.job is not None

    def findings(self, until: float) -> tuple[tuple[Any, ...], str]:
        """The findings, and a note when they could not be computed by ``until`` (``perf_counter`` time)."""
        assert self.job is not None, "the checks were started"
        outcome = self.job.outcome(until)
        if outcome.failure is Failure.TIMEOUT:
            return (), f"assumption checks (well-separation, vacuity) not finished within {until - self.started:.3g} s"
        if outcome.failure is Failure.MEMORY:
            return (), "assumption checks (well-separation, vacuity) ran out of memory"
        if not outcome.ok:
            return (), f"assumption checks not run: {outcome.reason.splitlines()[0]}"
        kind, value = outcome.value
        if kind == "value":
            return tuple(value), ""
        if kind == "timeout":
            return (), f"assumption checks (well-separation, vacuity) not finished within {until - self.started:.3g} s"
        return (), f"assumption checks not run: {value}"

    def stop(self) -> None:
        """Stop the worker if it still runs (an undecided answer, or an error)."""
        if self.job is not None:
            self.job.stop()


def _checks_body(backend: Any, problem: Any, options: Mapping[str, str], deadline: Deadline,
                 progress: Callable[..., None]) -> tuple[str, Any]:
    """In the checks' worker: ``("value", findings)``, or the kind and message of our error."""
    try:
        return "value", tuple(backend.check_assumptions(problem, options, deadline))
    except TimeLimitExceeded as exc:
        return "timeout", str(exc)
    except PlannersError as exc:
        return "error", str(exc)


def idle_core() -> bool:
    """True when a core this process may use is idle now: fewer tasks are runnable than there are
    cores (Linux: ``/proc/loadavg``'s running count, which includes this process); else False.

    Also False under ``--memory`` (an address-space limit on this process): a second worker would
    get a limit of its own and the two together could use twice what the command promised.
    """
    if memory_limited():
        return False
    try:
        cores = len(os.sched_getaffinity(0))
        running = runnable_tasks()
    except (OSError, AttributeError, ValueError, IndexError):
        return False
    return cores >= 2 and running < cores


def runnable_tasks() -> int:
    """The number of runnable tasks now (``/proc/loadavg``'s fourth field, this process included)."""
    with open("/proc/loadavg", "rb") as f:
        return int(f.read().split()[3].split(b"/")[0])


def memory_limited() -> bool:
    """True when this process runs under an address-space limit (``--memory``: ``runner._child``)."""
    import resource

    soft, _ = resource.getrlimit(resource.RLIMIT_AS)
    return soft != resource.RLIM_INFINITY


def start_checks(backend: Any, loaded: Problem, options: Mapping[str, str], deadline: Deadline) -> Checks | None:
    """The assumption checks of a game, to run beside its synthesis when a core is idle (``idle_core``;
    None: it has none, no core is idle, or no time is left: they run after the answer).

    A backend with ``after_fixpoint`` (gr1) has them started again when its fixpoint is decided
    after sifting, from the variable order it found (``Checks.restart``).
    """
    if not isinstance(backend, ExplainingBackend) or deadline.expired() or not idle_core():
        return None
    from .explain.hooks import has_assumptions

    problem = loaded.model if loaded.model is not None else loaded.spec
    if not has_assumptions(problem):
        return None
    prepare = getattr(backend, "prepare_checks", None)
    if prepare is not None:
        prepare()               # the imports both workers need, made once before the fork
    checks = Checks(backend, problem, options, deadline)
    checks.start()
    if checks.running and hasattr(backend, "after_fixpoint"):
        backend.after_fixpoint(checks.restart)
    return checks


def assumption_findings(backend: Any, loaded: Problem, options: Mapping[str, str], deadline: Deadline,
                        result: Result, checks: Checks | None = None) -> tuple[Result, list[str]]:
    """Issue 14's well-separation and vacuity warnings for a game a backend that explains has decided.

    They get what is left of the limit and at most ``solve_check_seconds`` (in proportion to the
    answer's time) after the answer; ``checks`` started beside the synthesis are read within that,
    else they run now. A note says so when they could not finish.
    """
    if result.status not in (Status.REALIZABLE, Status.UNREALIZABLE) or not isinstance(backend, ExplainingBackend):
        return result, []
    from .explain.hooks import assumption_warnings, finding_text, solve_check_seconds

    problem = loaded.model if loaded.model is not None else loaded.spec
    budget = deadline.within(solve_check_seconds(result.seconds))
    if checks is not None and checks.running:
        found, skipped = checks.findings(budget.at if budget.at is not None else float("inf"))
    else:
        found, skipped = assumption_warnings(problem, budget, backend, options)
    lines = [finding_text(f) for f in found] + ([f"{result.file}: note: {skipped}"] if skipped else [])
    details = dict(result.details)
    if found:
        details["findings"] = [f.to_json() for f in found]
    if skipped:
        details["assumption_checks"] = skipped
    return replace(result, details=details), lines


def _worker(group: tuple[str, ...], backend: Any, options: Mapping[str, str],
            defines: Mapping[str, int], seconds: float | None, start: float,
            progress: Callable[..., None]) -> dict[str, Any]:
    """The body of one input's worker: the deadline counts from ``start`` (the parent's clock)."""
    deadline = Deadline(seconds, start=start,
                        observer=lambda phase, done, total: progress(done, total, phase))
    return solve_input(group, backend, options, defines, deadline)


def failed(group: tuple[str, ...], backend: str, outcome: Outcome, limits: Limits) -> Result:
    """The record of a worker that was stopped, crashed, ran out of memory or raised."""
    status = {Failure.TIMEOUT: Status.TIMEOUT, Failure.MEMORY: Status.MEMOUT}.get(
        outcome.failure, Status.ERROR)  # type: ignore[arg-type]
    reason = outcome.reason.split("\n", 1)[0] or str(outcome.failure)
    details: dict[str, Any] = {"reason": reason}
    if outcome.failure is Failure.TIMEOUT and limits.timeout is not None:
        details["reason"] = f"no answer within the time limit of {limits.timeout:g} s (the worker was stopped)"
    if outcome.peak_memory_mb is not None:
        details["peak_memory_mb"] = round(outcome.peak_memory_mb, 1)
    return Result(status, backend, seconds=outcome.seconds, details=details, file=group[-1])


def missing(group: tuple[str, ...]) -> str | None:
    """The first file of ``group`` that does not exist (None: all do)."""
    return next((f for f in group if not Path(f).is_file()), None)


def solve_all(groups: Sequence[tuple[str, ...]], backend: Any, options: Mapping[str, str],
              defines: Mapping[str, int], limits: Limits, started: float,
              on_event: Callable[[Event], None] | None = None,
              on_result: Callable[[Result, list[str], str | None], None] | None = None) -> list[Result]:
    """Every input in order, each in its own worker; ``on_result`` sees each record as it arrives.

    ``backend`` None chooses per input (``default_backend``); ``on_result`` also gets the loader's
    warnings and the IPC plan file's text (None without a plan).
    """
    results: list[Result] = []
    name = backend.name if backend is not None else "default"
    for i, group in enumerate(groups):
        start = started if i == 0 else time.perf_counter()
        absent = missing(group)
        warnings: list[str] = []
        plan_text = None
        if absent is not None:
            result = input_error(group, name, [Diagnostic(
                "error", "no such file", Pos(absent, 0, 0), "an existing file")])
        else:
            task = Task(f"solve:{i}", _worker, (group, backend, dict(options), dict(defines),
                                                limits.timeout, start),
                        limits.timeout, limits.memory_mb, grace=KILL_GRACE, start=start)
            outcome = run_tasks([task], 1, on_event)[task.key]
            if outcome.ok:
                result = Result.from_json(outcome.value["result"])
                warnings = list(outcome.value["warnings"])
                plan_text = outcome.value.get("plan_text")
            else:
                result = failed(group, name, outcome, limits)
        results.append(result)
        if on_result is not None:
            on_result(result, warnings, plan_text)
    return results

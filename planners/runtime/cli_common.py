"""What ``planners synthesize``, ``verify`` and ``play`` share: loading, limits for the whole command, exit codes.

``--timeout`` and ``--memory`` hold for the whole command: its ``Deadline`` counts from the start
of the process (``planners.cli.command_started``), and the command's body runs in a worker of
``planners.runner``, the runner of ``solve`` and ``compare``, which limits the worker's address
space (``RLIMIT_AS``) and stops it shortly after the limit, so that a stage without a
``Deadline`` (a CUDD call, the explicit export) is bounded too. A worker that runs out of memory
(CUDD included: it ends the process itself) gives exit code 22, one stopped at the limit 23. The
body's output is gathered in the worker and written by the command when it ends. ``play`` reads
the terminal, so its body runs in the command's own process (``run_command(..., in_worker=False)``)
and only its explicit export runs in a worker (``planners.bounded``). Errors become a message (a bad input:
``FILE:LINE:COL``) and the exit codes of ``planners.exitcodes``, never a traceback.
"""

from __future__ import annotations

import io
import logging
import math
import sys
from contextlib import redirect_stderr, redirect_stdout
from pathlib import Path
from typing import Any, Callable, NoReturn, Sequence

import click

from adlne.errors import (BackendError, LoadError, OptionError, PlannersError, TimeLimitExceeded,
                          UnsupportedError)
from adlne.limits import Deadline
from adlne.model import Model
from planners.exitcodes import ExitCode
from planners.runner import Failure, Outcome, Task, run_tasks

log = logging.getLogger(__name__)

Body = Callable[[Deadline], int]
"""A command's body: its work under the command's ``Deadline``, returning the exit code."""


class InputProblem(PlannersError):
    """An input that cannot be used: a missing file, a problem of the wrong kind, a bad option."""


def command_limits(timeout: float | None, memory: str | None) -> tuple[float | None, int | None]:
    """``--timeout`` checked and ``--memory`` in megabytes (``planners.runner.parse_memory``)."""
    from planners.cli import memory_limit

    if timeout is not None and not 0 < timeout < math.inf:
        raise OptionError("--timeout must be a positive number of seconds")
    return timeout, memory_limit(memory)


def run_command(body: Body, timeout: float | None = None, memory: str | None = None, *,
                in_worker: bool = True) -> NoReturn:
    """Run ``body(deadline)`` under the command's limits; exit with its code, or with that of its failure.

    ``body`` is a top-level function (or a ``functools.partial`` of one) so that a worker can run it.
    """
    from planners.cli import command_started

    try:
        seconds, memory_mb = command_limits(timeout, memory)
    except OptionError as exc:
        click.echo(f"planners: {exc}", err=True)
        sys.exit(int(ExitCode.INPUT_ERROR))
    start = command_started()
    if not in_worker:
        sys.exit(int(exit_code_of(body, Deadline(seconds, start=start))))
    from planners.progress import Display

    task = Task("command", _worker, (body, seconds, start), seconds, memory_mb, start=start)
    with Display(True, {task.key: _command_name()}) as display:
        outcome = run_tasks([task], on_event=display)[task.key]
    sys.exit(int(_replay(outcome.value) if outcome.ok else _failure_code(outcome, seconds, memory_mb)))


def _command_name() -> str:
    ctx = click.get_current_context(silent=True)
    return ctx.command_path if ctx is not None else "planners"


def _worker(body: Body, seconds: float | None, start: float, progress: Callable[..., None]) -> tuple[int, str, str]:
    """In the worker: the body under the command's ``Deadline``; its exit code and what it wrote."""
    deadline = Deadline(seconds, start=start, observer=lambda phase, done, total: progress(done, total, phase))
    out, err = io.StringIO(), io.StringIO()
    with redirect_stdout(out), redirect_stderr(err):
        code = exit_code_of(body, deadline)
    return code, out.getvalue(), err.getvalue()


def _replay(value: tuple[int, str, str]) -> int:
    """Write what the worker's body wrote; its exit code."""
    code, out, err = value
    if out:
        click.echo(out, nl=False)
    if err:
        click.echo(err, nl=False, err=True)
    return code


def _failure_code(outcome: Outcome, seconds: float | None, memory_mb: int | None) -> int:
    """The message and exit code of a worker that gave no answer."""
    if outcome.failure is Failure.TIMEOUT:
        click.echo(f"planners: {TimeLimitExceeded(seconds or 0.0, 'running the command')} (the worker was stopped)",
                   err=True)
        return ExitCode.OUT_OF_TIME
    killed = outcome.exitcode is not None and outcome.exitcode < 0
    if outcome.failure is Failure.MEMORY or (outcome.failure is Failure.CRASH and memory_mb is not None and killed):
        limit = f"--memory {memory_mb}M; " if memory_mb is not None else ""
        click.echo(f"planners: out of memory ({limit}{outcome.cause})", err=True)
        return ExitCode.OUT_OF_MEMORY
    log.debug("the command's worker failed: %s", outcome.reason)
    under = f" (under --memory {memory_mb}M)" if memory_mb is not None else ""
    click.echo(f"planners: the command failed: {outcome.reason.splitlines()[0]}{under}", err=True)
    return ExitCode.CRITICAL_ERROR


def exit_code_of(body: Body, deadline: Deadline) -> int:
    """Run the command body; our errors become a message and their exit code."""
    try:
        return int(body(deadline))
    except LoadError as exc:
        for d in exc.diagnostics:
            click.echo(d.format(), err=True)
        return ExitCode.INPUT_ERROR
    except TimeLimitExceeded as exc:
        click.echo(f"planners: {exc}", err=True)
        return ExitCode.OUT_OF_TIME
    except MemoryError:
        click.echo("planners: out of memory (--memory)", err=True)
        return ExitCode.OUT_OF_MEMORY
    except (OptionError, InputProblem) as exc:
        click.echo(f"planners: {exc}", err=True)
        return ExitCode.INPUT_ERROR
    except UnsupportedError as exc:
        click.echo(f"planners: unsupported: {exc}", err=True)
        return ExitCode.UNSUPPORTED
    except (BackendError, PlannersError) as exc:
        click.echo(f"planners: {exc}", err=True)
        return ExitCode.CRITICAL_ERROR


def load_model(files: Sequence[str], defines: Sequence[str], deadline: Deadline | None = None
               ) -> tuple[Model, str, dict[str, int] | None]:
    """One ADLnE or PDDL problem, loaded under ``deadline``: its model, its ADLnE text (PDDL is converted), the ``-D`` values.

    The ``-D`` values of a PDDL problem are None (its text is a conversion, with nothing to override).
    """
    from planners.inputs import group_files, load_problem, parse_defines

    try:
        defs = parse_defines(defines)
        groups = group_files(list(files))
    except PlannersError as exc:
        raise InputProblem(str(exc)) from None
    if len(groups) != 1:
        raise InputProblem("one problem is expected: an .adl file, or a PDDL domain and problem")
    for f in groups[0]:
        if not Path(f).is_file():
            raise InputProblem(f"{f}: no such file")
    try:
        problem = load_problem(groups[0], defs, deadline=deadline)
    except LoadError:
        raise
    except PlannersError as exc:
        raise InputProblem(str(exc)) from None
    if problem.model is None:
        raise InputProblem(f"{problem.file}: a GR(1) specification has no actions to run; use an ADLnE "
                           f"or PDDL problem")
    if len(groups[0]) == 1:
        source = Path(groups[0][0]).read_text(encoding="utf-8")
    else:
        from adlne.pddl.to_adl import model_to_adl

        source = model_to_adl(problem.model, header=f"converted from {groups[0][0]} and {groups[0][1]}")
        return problem.model, source, None
    return problem.model, source, defs

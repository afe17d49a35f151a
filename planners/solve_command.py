"""The body of ``planners solve`` without click: its output, messages and exit code.

``planners.cli``'s click command and ``planners.lean``'s plain reading of the same command line
both call ``solve_files``, so a solve prints the same whichever read its arguments; ``echo``
writes as ``click.echo`` does (a line, flushed; ANSI styles stripped when not on a terminal).
"""

from __future__ import annotations

import logging
import sys
from pathlib import Path
from typing import Any, Callable, Sequence

from adlne.errors import BackendError, LoadError, OptionError, PlannersError, TimeLimitExceeded, UnsupportedError

from .base import Result
from .exitcodes import ExitCode, worst
from .inputs import PDDL_READER_OPTIONS, group_files, parse_defines, parse_opts

log = logging.getLogger("planners")

_ANSI = None   # click's pattern of an ANSI style sequence, compiled on first use


def echo(message: str, err: bool = False) -> None:
    """``message`` and a newline on stdout (``err``: stderr), flushed, as ``click.echo`` writes it."""
    stream = sys.stderr if err else sys.stdout
    if stream is None:
        return
    out = message + "\n"
    if "\033" in out and not _isatty(stream):
        global _ANSI
        if _ANSI is None:
            import re

            _ANSI = re.compile(r"\033\[[0-?]*[ -/]*[@-~]")
        out = _ANSI.sub("", out)
    stream.write(out)
    stream.flush()


def _isatty(stream: Any) -> bool:
    try:
        return bool(stream.isatty())
    except Exception:  # noqa: BLE001 - as click: a stream that cannot tell is no terminal
        return False


def error_code(exc: PlannersError) -> int:
    """Print one of our errors (a load error: its diagnostics); its exit code (23 time, 34 unsupported, 32 backend, else 33)."""
    if isinstance(exc, LoadError):
        for d in exc.diagnostics:
            echo(d.format(), err=True)
        return ExitCode.INPUT_ERROR
    echo(f"planners: {exc}", err=True)
    if isinstance(exc, TimeLimitExceeded):
        return ExitCode.OUT_OF_TIME
    if isinstance(exc, UnsupportedError):
        return ExitCode.UNSUPPORTED
    if isinstance(exc, BackendError):
        return ExitCode.CRITICAL_ERROR
    return ExitCode.INPUT_ERROR


def guard(fn: Callable[[], Any]) -> Any:
    """Run ``fn``; our errors become a message and an exit code (33: input), never a traceback."""
    try:
        return fn()
    except PlannersError as exc:
        sys.exit(error_code(exc))


def memory_limit(text: str | None) -> int | None:
    """``--memory`` in megabytes (``planners.runner.parse_memory``); a bad size is an ``OptionError`` (33)."""
    from .runner import parse_memory

    try:
        return parse_memory(text)
    except ValueError as exc:
        raise OptionError(f"--memory: {exc}") from None


def format_result(r: Result) -> str:
    """Readable text of one result (a PDDL problem's plan under its PDDL names)."""
    head = f"{r.file}: {r.backend}: {r.status.value}"
    if r.length is not None:
        head += f", {r.length} steps"
    if r.cost is not None:
        head += f", cost {r.cost}"
    head += f", {r.seconds:.3f} s"
    lines = [head]
    if r.plan is not None:
        width = len(str(len(r.plan)))
        names = r.details.get("pddl_plan") or r.plan
        lines += [f"  {i:>{width}}  {a}" for i, a in enumerate(names, 1)]
    d = dict(r.details)
    d.pop("pddl_plan", None)
    for key in ("reason", "explanation", "guarantee", "witness_text"):
        if key in d:
            text = str(d.pop(key))
            label = "why" if key == "witness_text" else key
            lines.append(f"  {label}: " + text.replace("\n", "\n    "))
    shown = str(r.details.get("reason", ""))
    simple = {k: v for k, v in d.items()
              if isinstance(v, (int, float, str, bool)) and len(str(v)) < 80 and str(v) != shown}
    if simple:
        lines.append("  " + ", ".join(f"{k}={v}" for k, v in simple.items()))
    return "\n".join(lines)


def diagnostic_text(d: dict[str, Any]) -> str:
    """A diagnostic of an input-error record as the loader prints it."""
    from adlne.errors import Diagnostic
    from adlne.model import Pos

    return Diagnostic(d["severity"], d["message"], Pos(d["file"], d["line"], d["column"]),
                      d.get("expected", "")).format()


def solve_files(files: Sequence[str], backend_name: str | None, opts: Sequence[str], timeout: float | None,
                memory: str, as_json: bool, plan_file: str | None, defines: Sequence[str],
                policy_file: str | None, started: float) -> int:
    """``planners solve``: every input in its own worker, one answer each; the exit code (the worst).

    ``started``: when the command started (``perf_counter`` time), where its limits count from.
    Our errors (a bad option, an unknown backend) raise ``PlannersError`` (``guard`` prints them).
    """
    from .base import parse_options
    from .batch import Limits, exit_code, solve_all
    from .progress import Display
    from .registry import get

    limits = Limits(timeout, memory_limit(memory))
    options = parse_opts(opts)
    backend = None
    if backend_name is not None:
        backend = get(backend_name)  # an unknown backend or option fails before any file is read
        parse_options(backend, {k: v for k, v in options.items() if k not in PDDL_READER_OPTIONS})
    defs = parse_defines(defines)
    codes: list[ExitCode] = []
    written = 0

    def show(result: Result, warnings: list[str], plan_text: str | None = None) -> None:
        nonlocal written
        codes.append(exit_code(result))
        if plan_file and plan_text is not None:
            written += 1
            target = plan_file if len(groups) == 1 else f"{plan_file}.{written}"
            Path(target).write_text(plan_text, encoding="utf-8")
            log.info("wrote the plan of %s to %s", result.file, target)
        if as_json:
            import json

            echo(json.dumps(result.to_json()))
            return
        for w in warnings:
            echo(w, err=True)
        if result.details.get("input_error"):
            for d in result.details["diagnostics"]:
                echo(diagnostic_text(d), err=True)
            if not result.details["diagnostics"]:          # a bad option: its reason
                echo(f"{result.file}: {result.details.get('reason', '')}", err=True)
            return
        echo(format_result(result))

    groups = group_files(list(files))
    if policy_file:
        if backend_name not in (None, "gr1"):
            raise PlannersError("--policy: only the gr1 backend writes FOND policies")
        if "policy" in options:
            raise PlannersError("--policy and --opt policy=... name the policy file twice")
        if len(groups) > 1:
            raise PlannersError("--policy: one input at a time (the policy names its problem)")
        options["policy"] = str(Path(policy_file).resolve())
    labels = {f"solve:{i}": f"{g[-1]} ({backend_name or 'default backend'})" for i, g in enumerate(groups)}
    with Display(not as_json, labels) as display:
        solve_all(groups, backend, options, defs, limits, started, display, show)
    return worst(codes)

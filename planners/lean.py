"""The ``planners`` script: ``planners solve`` with plain arguments read without click; the rest by click.

A solve of a small game spends most of its process importing; click and what it pulls in
(``inspect``'s users, ``uuid``, ``platform``, ``datetime``, its types and terminal helpers) are
about 15-20 ms of a 0.2 s process that needs none of them to read ``solve FILE... --backend gr1``.
``solve_args`` reads only a command line whose every token it understands the way click does
(the options of ``planners.cli.solve_cmd`` with a value each, ``--json``, files); anything else
(``--help``, a global option, another command, a value click would reject, ``--plan-file``'s
optional value, ``--``, a file named like an option) goes to click, which prints its own
messages. Both run ``planners.solve_command.solve_files``, so output and exit codes are the same.
"""

from __future__ import annotations

import atexit
import os
import sys
import threading
import time
from typing import Any, NoReturn, Sequence


def process_start() -> float:
    """When this process started, on the ``perf_counter`` clock (Linux: from ``/proc/self/stat``).

    The command's one ``Deadline`` counts from here, so the interpreter's own start-up and the
    imports are inside the limit too; elsewhere it counts from this module's import.
    """
    now = time.perf_counter()
    try:
        with open("/proc/self/stat", "rb") as f:
            fields = f.read().rsplit(b")", 1)[1].split()
        started = int(fields[19]) / os.sysconf("SC_CLK_TCK")  # seconds after boot
        age = time.clock_gettime(time.CLOCK_BOOTTIME) - started
    except (OSError, ValueError, IndexError, AttributeError):
        return now
    return now - age if 0 <= age < 60 else now


COMMAND_START = process_start()  # the command's one clock

# solve's options that take one value: the keyword of ``solve_files`` each fills, repeatable or not
_VALUED = {"-b": "backend_name", "--backend": "backend_name", "--opt": "opts", "--timeout": "timeout",
           "--memory": "memory", "--policy": "policy_file", "-D": "defines"}
_MULTIPLE = ("opts", "defines")


def solve_args(argv: Sequence[str]) -> dict[str, Any] | None:
    """The keywords of ``solve_files`` for ``solve ...`` as click reads it, or None: leave it to click."""
    if not argv or argv[0] != "solve":
        return None
    got: dict[str, Any] = {"files": [], "backend_name": None, "opts": [], "timeout": None, "memory": "none",
                           "as_json": False, "plan_file": None, "defines": [], "policy_file": None}
    seen: set[str] = set()
    rest = list(argv[1:])
    while rest:
        token = rest.pop(0)
        if token == "--json":
            got["as_json"] = True
            continue
        if len(token) < 2 or token[0] != "-":
            got["files"].append(token)       # an argument ("-" alone too, as click)
            continue
        name, value = _split(token)
        if name is None:
            return None
        if value is None:
            if not rest or rest[0][:1] == "-":
                return None                  # a missing value, or one click reads differently
            value = rest.pop(0)
        key = _VALUED[name]
        if key in _MULTIPLE:
            got[key].append(value)
        elif key in seen:
            return None                      # given twice: click's own rule
        else:
            seen.add(key)
            got[key] = value
    if not got["files"] or not _timeout(got):
        return None
    got["files"], got["opts"], got["defines"] = tuple(got["files"]), tuple(got["opts"]), tuple(got["defines"])
    return got


def _split(token: str) -> tuple[str | None, str | None]:
    """``(option, value)`` of ``--name=value``, ``--name``, ``-bVALUE`` or ``-b`` (name None: not solve's)."""
    if token.startswith("--"):
        name, eq, value = token.partition("=")
        if name not in _VALUED:
            return None, None
        return name, (value if eq else None)
    name = token[:2]
    if name not in _VALUED:
        return None, None
    return name, (token[2:] or None)


def _timeout(got: dict[str, Any]) -> bool:
    """``--timeout`` as click's ``FloatRange(min=0, min_open=True)`` and ``positive_seconds`` take it."""
    text = got["timeout"]
    if text is None:
        return True
    try:
        value = float(text)
    except ValueError:
        return False
    if not 0 < value < float("inf"):
        return False
    got["timeout"] = value
    return True


def _plain_streams() -> bool:
    """True when stdout and stderr are text streams click would write to as they are (not ASCII)."""
    import codecs

    for stream in (sys.stdout, sys.stderr):
        try:
            if stream is None or codecs.lookup(stream.encoding or "ascii").name == "ascii":
                return False
        except (LookupError, AttributeError):
            return False
    return True


def run(args: Sequence[str] | None = None, prog_name: str = "planners") -> NoReturn:
    """The ``planners`` script (and ``python -m planners``): a plain solve here, anything else by click."""
    argv = list(sys.argv[1:] if args is None else args)
    got = solve_args(argv)
    complete = f"_{prog_name.replace('-', '_').replace('.', '_')}_COMPLETE".upper()
    if got is None or complete in os.environ or not _plain_streams():
        from .cli import run as click_run

        click_run(argv, prog_name)
    exit_now(solve(got))


def solve(got: dict[str, Any]) -> int:
    """``solve_files`` as click's ``main`` and ``solve_cmd`` run it: logging set up, our errors
    printed (``guard``), ^C as ``Aborted!`` (status 1), a closed stdout a quiet status 1."""
    import errno
    import logging

    from .solve_command import echo, guard, solve_files

    logging.basicConfig(level=logging.WARNING, format="%(levelname)s %(name)s: %(message)s")
    try:
        try:
            return guard(lambda: solve_files(**got, started=COMMAND_START))
        except SystemExit as exc:
            return exc.code  # type: ignore[return-value]
        except OSError as exc:
            if exc.errno != errno.EPIPE:
                raise
            sys.stdout, sys.stderr = _Quiet(sys.stdout), _Quiet(sys.stderr)
            return 1
    except (EOFError, KeyboardInterrupt):
        echo("", err=True)
        echo("Aborted!", err=True)
        return 1


class _Quiet:
    """A stream whose flush ignores a closed pipe (click's ``_PacifyFlushWrapper``)."""

    def __init__(self, wrapped: Any):
        self.wrapped = wrapped

    def flush(self) -> None:
        try:
            self.wrapped.flush()
        except OSError as e:
            import errno

            if e.errno != errno.EPIPE:
                raise

    def __getattr__(self, attr: str) -> Any:
        return getattr(self.wrapped, attr)


def exit_now(code: Any) -> NoReturn:
    """End the process with ``code`` as ``sys.exit`` would, without tearing down its modules.

    The exit functions run (``logging`` flushes its handlers) and the standard streams are
    flushed; what is skipped is the interpreter's teardown of every module and object (about
    70 ms of CPU after the imports of a ``gr1`` solve, a quarter of a small problem's process).
    A code that is not a number, or a thread that is still running, takes the ordinary way.
    """
    others = [t for t in threading.enumerate() if t is not threading.main_thread() and not t.daemon]
    if not (code is None or isinstance(code, int)) or any(t.is_alive() for t in others):
        raise SystemExit(code)
    atexit._run_exitfuncs()
    status = int(code or 0)
    for stream in (sys.stdout, sys.stderr):
        try:
            if stream is not None:
                stream.flush()
        except (OSError, ValueError):   # a closed pipe: Python's own exit status for it
            status = status or 120
    os._exit(status)

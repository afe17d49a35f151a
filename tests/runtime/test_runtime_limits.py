"""The limits of ``synthesize``, ``verify`` and ``play``: the body in a worker of ``planners.runner``.

Bodies that misbehave as a stage without a ``Deadline`` would (a CUDD call, the explicit export):
the command still ends at its limit, with exit code 23 or 22 and the documented message.
"""

from __future__ import annotations

import os
import time

import click
import pytest

from adlne.errors import TimeLimitExceeded, TooLargeError, UnsupportedError
from adlne.limits import Deadline
from planners.bounded import bounded
from planners.runtime.cli_common import run_command


def _exit_code(capsys: pytest.CaptureFixture[str], body, timeout: float | None = None,
               memory: str | None = None) -> tuple[int, str, str]:
    with pytest.raises(SystemExit) as info:
        run_command(body, timeout, memory)
    out, err = capsys.readouterr()
    return int(info.value.code), out, err


def talks(deadline: Deadline) -> int:
    click.echo("an answer")
    click.echo("a note", err=True)
    return 12


def ignores_the_deadline(deadline: Deadline) -> int:
    time.sleep(30)
    return 0


def aborts(deadline: Deadline) -> int:
    os.abort()


def dies_as_cudd_does(deadline: Deadline) -> int:
    os.write(2, b"CUDD: out of memory allocating 8388608 bytes\n")
    os._exit(1)


def raises_too_large(deadline: Deadline) -> int:
    raise TooLargeError("more than 3 states")


def test_the_body_runs_in_a_worker_and_its_output_and_code_come_back(capsys) -> None:
    code, out, err = _exit_code(capsys, talks)
    assert (code, out, err) == (12, "an answer\n", "a note\n")
    code, out, err = _exit_code(capsys, raises_too_large)
    assert code == 34 and err == "planners: unsupported: more than 3 states\n"


def test_a_body_that_ignores_the_deadline_is_stopped_at_the_limit(capsys) -> None:
    start = time.perf_counter()
    code, _out, err = _exit_code(capsys, ignores_the_deadline, timeout=0.3)
    assert time.perf_counter() - start < 5
    assert code == 23
    assert err == "planners: time limit of 0.3 s reached while running the command (the worker was stopped)\n"


def test_running_out_of_memory_is_exit_code_22(capsys) -> None:
    code, _out, err = _exit_code(capsys, dies_as_cudd_does, memory="300M")
    assert code == 22
    assert err == ("CUDD: out of memory allocating 8388608 bytes\n"     # CUDD's own words, passed on
                   "planners: out of memory (--memory 300M; CUDD could not allocate)\n")
    code, _out, err = _exit_code(capsys, aborts, memory="300M")
    assert code == 22 and err == "planners: out of memory (--memory 300M; killed by SIGABRT)\n"
    code, _out, err = _exit_code(capsys, aborts)          # without a memory limit a crash is a crash
    assert code == 32 and err == "planners: the command failed: crashed (killed by SIGABRT)\n"


def test_bad_limits_are_input_errors(capsys) -> None:
    assert _exit_code(capsys, talks, memory="lots")[:3:2] == (
        33, "planners: --memory: expected a memory size such as 512M or 2G, got 'lots'\n")
    for bad in (0.0, -1.0, float("nan"), float("inf")):
        assert _exit_code(capsys, talks, timeout=bad)[:3:2] == (
            33, "planners: --timeout must be a positive number of seconds\n")


def _too_large() -> None:
    raise TooLargeError("the explicit controller has more than 3 states")


def test_a_stage_without_a_deadline_is_bounded_in_a_forked_worker() -> None:
    assert bounded(sorted, ((3, 1, 2),), Deadline(10), "sorting") == [1, 2, 3]
    start = time.perf_counter()
    with pytest.raises(TimeLimitExceeded, match=r"^time limit of 0\.3 s reached while sleeping$"):
        bounded(time.sleep, (30,), Deadline(0.3), "sleeping")
    assert time.perf_counter() - start < 5
    with pytest.raises(UnsupportedError, match="^the explicit controller has more than 3 states$"):
        bounded(_too_large, (), Deadline(10), "exporting")

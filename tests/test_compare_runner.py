"""Worker processes with time and memory limits (planners.runner)."""

from __future__ import annotations

import pytest

from planners.runner import Failure, Task, parse_memory, run_tasks
from tests import compare_helpers as h


def test_a_value_and_its_progress_come_back():
    events = []
    out = run_tasks([Task("ok", h.double, (21,))], on_event=events.append)
    assert out["ok"].ok and out["ok"].value == 42
    assert [(e.kind, e.done, e.total) for e in events] == [
        ("start", 0, 0), ("progress", 1, 3), ("progress", 2, 3), ("progress", 3, 3), ("done", 0, 0)]
    assert out["ok"].peak_memory_mb is not None and out["ok"].peak_memory_mb > 0


def test_every_failure_is_reported_and_the_others_go_on():
    tasks = [Task("abort", h.abort), Task("exit", h.exit_seven),
             Task("slow", h.sleep_forever, timeout=0.5),
             Task("hog", h.allocate_forever, memory_mb=400),
             Task("raise", h.divide_by_zero), Task("pickle", h.unpicklable),
             Task("ok", h.double, (5,))]
    out = run_tasks(tasks, jobs=3)
    assert list(out) == ["abort", "exit", "slow", "hog", "raise", "pickle", "ok"]
    assert out["abort"].failure is Failure.CRASH
    assert out["abort"].reason == "crashed (killed by SIGABRT)"
    assert out["exit"].failure is Failure.CRASH
    assert out["exit"].reason == "crashed (exited with code 7 without a result)"
    assert out["slow"].failure is Failure.TIMEOUT
    assert "time limit of 0.5 s" in out["slow"].reason
    assert out["hog"].failure is Failure.MEMORY
    assert out["hog"].reason == "out of memory (MemoryError); limit 400 MB"
    assert out["raise"].failure is Failure.EXCEPTION
    assert out["raise"].reason.startswith("ZeroDivisionError: division by zero")
    assert out["pickle"].failure is Failure.EXCEPTION
    assert out["pickle"].reason.startswith("cannot send the result")
    assert out["ok"].value == 10


def test_a_crash_under_a_memory_limit_mentions_the_limit():
    out = run_tasks([Task("abort", h.abort, memory_mb=1024)])
    assert out["abort"].reason == "crashed (killed by SIGABRT); perhaps out of memory (limit 1024 MB)"
    assert out["abort"].cause == "killed by SIGABRT" and out["abort"].exitcode == -6


def test_cudd_ending_the_worker_is_a_memory_failure():
    out = run_tasks([Task("cudd", h.cudd_dies, memory_mb=40), Task("plain", h.exit_one)])
    assert out["cudd"].failure is Failure.MEMORY
    assert out["cudd"].reason == "out of memory (CUDD could not allocate); limit 40 MB"
    assert out["cudd"].cause == "CUDD could not allocate" and out["cudd"].exitcode == 1
    # the same exit status without CUDD's message is a crash
    assert out["plain"].failure is Failure.CRASH and out["plain"].exitcode == 1


def test_what_a_worker_writes_to_its_standard_error_reaches_the_parent(capsys):
    out = run_tasks([Task("talk", h.write_to_stderr), Task("cudd", h.cudd_dies)])
    assert out["talk"].value == 1
    err = capsys.readouterr().err
    assert "a line from the worker: é\n" in err
    assert "CUDD: out of memory allocating 8388608 bytes\n" in err


@pytest.mark.parametrize("text,mb", [("512", 512), ("512M", 512), ("2G", 2048), ("1.5g", 1536),
                                     ("none", None), ("0", None), (None, None), (300, 300)])
def test_memory_sizes(text, mb):
    assert parse_memory(text) == mb


@pytest.mark.parametrize("text", ["lots", "-3G", "2T"])
def test_bad_memory_sizes(text):
    with pytest.raises(ValueError):
        parse_memory(text)


def test_a_memory_limited_worker_runs_blas_single_threaded(monkeypatch):
    """OpenBLAS's thread stacks under RLIMIT_AS printed warnings at numpy's import (regression)."""
    monkeypatch.delenv("OPENBLAS_NUM_THREADS", raising=False)
    out = run_tasks([Task("limited", h.blas_threads, memory_mb=2000), Task("free", h.blas_threads)])
    assert out["limited"].value == "1" and out["free"].value is None


def test_a_worker_may_start_workers_of_its_own():
    """Workers are not daemonic: the assumption checks run in a worker of the solving worker (regression)."""
    out = run_tasks([Task("outer", h.fork_a_worker)])
    assert out["outer"].ok and out["outer"].value == 8

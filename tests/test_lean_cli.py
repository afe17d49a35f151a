"""``planners solve`` read without click (``planners.lean``): the same arguments, output and exit codes as click's.

``solve_args`` must read a command line exactly as click's ``solve`` command does, or leave it
to click (None); the two ways must then print the same and end with the same status.
"""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

from planners.cli import solve_cmd
from planners.lean import solve_args
from tests.helpers import SMALL_SLUGSIN

ROOT = Path(__file__).resolve().parents[1]
VAULT = str(ROOT / "examples" / "vault.adl")


READ_HERE = [
    ["solve", "a.adl"],
    ["solve", "a.adl", "b.adl", "--json"],
    ["solve", "--backend", "gr1", "a.slugsin"],
    ["solve", "a.slugsin", "-b", "sat", "--json", "--json"],
    ["solve", "a.slugsin", "-bgr1"],
    ["solve", "a.slugsin", "--backend=goap", "--opt", "x=1", "--opt=y=2"],
    ["solve", "a.adl", "-D", "N=3", "-DM=4", "--timeout", "2.5", "--memory", "512M"],
    ["solve", "a.adl", "--timeout=1e1", "--memory=none", "--policy", "p.json"],
    ["solve", "-", "a.adl"],
    ["solve", "a.adl", "--opt", "k="],
]

LEFT_TO_CLICK = [
    [], ["check", "a.adl"], ["-v", "solve", "a.adl"], ["solve"], ["solve", "--help"], ["solve", "-h", "a"],
    ["solve", "a.adl", "--backend"], ["solve", "a.adl", "--backend", "-x"], ["solve", "a.adl", "-b", "gr1", "-b", "sat"],
    ["solve", "a.adl", "--timeout", "0"], ["solve", "a.adl", "--timeout", "-1"], ["solve", "a.adl", "--timeout", "inf"],
    ["solve", "a.adl", "--timeout", "nan"], ["solve", "a.adl", "--timeout", "soon"], ["solve", "a.adl", "--json=1"],
    ["solve", "a.adl", "--plan-file"], ["solve", "a.adl", "--plan-file", "p"], ["solve", "--", "-a.adl"],
    ["solve", "a.adl", "--back", "gr1"], ["solve", "a.adl", "-x"], ["solve", "a.adl", "--memory", "1G", "--memory", "2G"],
]


@pytest.mark.parametrize("argv", READ_HERE, ids=" ".join)
def test_what_lean_reads_click_reads_the_same(argv: list[str]) -> None:
    got = solve_args(argv)
    assert got is not None
    params = solve_cmd.make_context("solve", list(argv[1:])).params
    assert got == params


@pytest.mark.parametrize("argv", LEFT_TO_CLICK, ids=lambda a: " ".join(a) or "(none)")
def test_anything_else_is_left_to_click(argv: list[str]) -> None:
    assert solve_args(argv) is None


def _run(tmp_path: Path, lean: bool, *args: str) -> tuple[int, str, str]:
    """One process: ``python -m planners ARGS`` (lean) or click's ``planners.cli.run``; times blanked."""
    code = "from planners.lean import run; run()" if lean else "from planners.cli import run; run()"
    proc = subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True, timeout=120,
                          cwd=str(tmp_path))
    return proc.returncode, _timeless(proc.stdout), _timeless(proc.stderr)


def _timeless(text: str) -> str:
    """``text`` without what differs run to run: times (a record's ``seconds``, ``, 0.012 s``, a search's
    rate), the worker's peak memory."""
    lines = []
    for line in text.splitlines():
        if line.startswith("{"):
            record = json.loads(line)
            record.pop("seconds", None)
            record.get("details", {}).pop("seconds", None)
            line = json.dumps(record)
        line = re.sub(r", [0-9.]+ s$", ", T s", line)
        lines.append(re.sub(r"\b(peak_memory_mb|seconds|expansions_per_second)=[0-9.e-]+", r"\1=X", line))
    return "\n".join(lines)


CASES = [
    ("text", ["{small}", "--backend", "gr1"]),
    ("json", ["{small}", "--backend", "gr1", "--json"]),
    ("default backend, two inputs", ["{small}", VAULT, "--timeout", "60"]),
    ("-D on a game", [VAULT, "-D", "N=2", "{small}"]),
    ("missing file", ["{tmp}/absent.adl", "--json"]),
    ("unknown backend", ["{small}", "--backend", "nope"]),
    ("bad option", ["{small}", "--backend", "gr1", "--opt", "colour=blue"]),
    ("bad memory", ["{small}", "--memory", "12Q"]),
    ("bad define", [VAULT, "-D", "N=five"]),
    ("syntax error", ["{tmp}/bad.adl"]),
    ("policy for sat", ["{small}", "--backend", "sat", "--policy", "p.json"]),
]


@pytest.mark.parametrize("name, args", CASES, ids=[c[0] for c in CASES])
def test_lean_and_click_print_the_same_and_exit_alike(tmp_path: Path, name: str, args: list[str]) -> None:
    small = tmp_path / "small.slugsin"
    small.write_text(SMALL_SLUGSIN)
    (tmp_path / "bad.adl").write_text("var x: bool\nGoal({y})\n")
    argv = ["solve"] + [a.format(small=small, tmp=tmp_path) for a in args]
    assert solve_args(argv) is not None
    lean, click = _run(tmp_path, True, *argv), _run(tmp_path, False, *argv)
    assert lean == click
    assert "Traceback" not in lean[2]
    if name == "json":
        assert lean[0] == 0 and json.loads(lean[1])["status"] == "realizable"
    if name in ("missing file", "unknown backend", "bad option", "bad memory", "bad define", "syntax error"):
        assert lean[0] == 33, lean

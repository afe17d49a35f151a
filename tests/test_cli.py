"""The ``planners`` command: exit codes, messages, JSON shape, ``-D`` overrides."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from click.testing import CliRunner

from planners.cli import main
from planners.registry import GROUP, get, registered
from adlne.errors import PlannersError

ROOT = Path(__file__).resolve().parents[1]
VAULT = str(ROOT / "examples" / "vault.adl")


def run(*args: str) -> tuple[int, str, str]:
    r = CliRunner().invoke(main, list(args))
    return r.exit_code, r.stdout, r.stderr


def test_our_backends_are_entry_points() -> None:
    found = registered()
    assert {"gr1", "sat", "goap"} <= set(found)
    assert all(found[n].distribution == "planners" for n in ("gr1", "sat", "goap"))
    assert GROUP == "planners.backends"


def test_unknown_backend_is_a_clear_error() -> None:
    with pytest.raises(PlannersError, match="no backend named 'nope' \\(installed: .*gr1"):
        get("nope")
    code, out, err = run("solve", VAULT, "--backend", "nope")
    assert code == 33 and "no backend named 'nope'" in err and "Traceback" not in err


def test_missing_file_and_bad_define_are_messages_not_tracebacks(tmp_path: Path) -> None:
    code, _, err = run("check", str(tmp_path / "absent.adl"))
    assert code == 33 and "absent.adl: error: no such file" in err
    code, _, err = run("check", VAULT, "-D", "N")
    assert code == 33 and "-D 'N': expected NAME=INT" in err
    code, _, err = run("check", VAULT, "-D", "N=five")
    assert code == 33 and "'five' is not an integer" in err


def test_a_pddl_domain_needs_its_problem(tmp_path: Path) -> None:
    d = tmp_path / "domain.pddl"
    d.write_text("(define (domain d))")
    code, _, err = run("check", str(d))
    assert code == 33 and "needs its problem file after it" in err


def test_check_gives_every_input_its_answer_under_the_limit(tmp_path: Path) -> None:
    """Regression: ``check --timeout`` (help: "Time limit of each input") held one limit for the
    whole command and stopped at the first input past it, so the inputs after it got no answer."""
    big = tmp_path / "big.slugsin"
    big.write_text("[INPUT]\na\n[OUTPUT]\nb\n[SYS_TRANS]\n" + "| " * 400_000 + "b' " * 400_001 + "\n")
    code, out, err = run("check", str(big), VAULT, "--timeout", "0.2")
    assert code == 23
    assert f"{big}: timeout: time limit of 0.2 s reached while loading: reading the Slugs file" in err
    assert f"{VAULT}: ok (13 variables, 14 actions)" in out
    code, out, err = run("check", str(tmp_path / "absent.adl"), str(big), VAULT, "--timeout", "0.2")
    assert code == 33 and "absent.adl: error: no such file" in err and out.count(": ok (") == 1


def test_check_reports_the_error_position(tmp_path: Path) -> None:
    bad = tmp_path / "bad.adl"
    bad.write_text("var x: bool\nGoal({y})\n")
    code, _, err = run("check", str(bad))
    assert code == 33
    assert f"{bad}:2:7: error:" in err and "y" in err and "Traceback" not in err


def test_check_and_show_the_vault() -> None:
    code, out, _ = run("check", VAULT)
    assert code == 0 and out.startswith(f"{VAULT}: ok")
    code, out, _ = run("show", VAULT)
    assert code == 0
    lines = [ln.strip() for ln in out.splitlines()]
    numbered = [ln for ln in lines if ln[:3].strip().isdigit()]
    assert numbered[:1] == ["1  moveTo[1]"] and "6  moveToDockingArea" in numbered
    assert "12  unDock" in numbered and "14  chargeBattery" in numbered


def test_define_overrides_a_constant() -> None:
    code, out, _ = run("show", VAULT, "-D", "N=8")
    assert code == 0 and "moveTo[8]" in out and "17  survey[8]" in "\n".join(ln.strip() for ln in out.splitlines())


def test_solve_json_shape() -> None:
    code, out, _ = run("solve", VAULT, "--backend", "sat", "--json")
    assert code == 0
    obj = json.loads(out.strip().splitlines()[0])
    assert list(obj) == ["file", "backend", "status", "plan", "length", "cost", "seconds", "optimal",
                         "details"]
    assert obj["status"] == "plan" and obj["length"] == 13 == len(obj["plan"])


def test_unknown_option_is_refused() -> None:
    code, _, err = run("solve", VAULT, "--backend", "sat", "--opt", "colour=blue")
    assert code == 33 and "has no option 'colour'" in err


def test_python_dash_m_planners_is_the_command_line(tmp_path):
    """``python -m planners`` runs the CLI (named ``planners`` in its help), with its exit codes."""
    import subprocess
    import sys

    out = subprocess.run([sys.executable, "-m", "planners", "--help"], capture_output=True, text=True)
    assert out.returncode == 0 and out.stdout.startswith("Usage: planners ")
    bad = tmp_path / "bad.adl"
    bad.write_text("domain d\nvar x: bool\nvar x y\n", encoding="utf-8")
    out = subprocess.run([sys.executable, "-m", "planners", "check", str(bad)], capture_output=True, text=True)
    assert out.returncode == 33 and "bad.adl:3:7: error: syntax error" in out.stderr + out.stdout

"""``planners explain``: the exact output on tgrid.adl -D FAIR=0, JSON, exit codes, errors, limits."""

from __future__ import annotations

import json

import pytest

from tests.explain_helpers import at_root, run  # noqa: F401 (at_root: a fixture)

pytestmark = pytest.mark.usefixtures("at_root")  # the expected outputs name the files from the root

TGRID_FAIR0 = """\
examples/tgrid.adl: unrealizable; a minimal unrealizable core (11 fixpoint checks, S s)
  examples/tgrid.adl:53:1  Goal: y = 2
      | Goal({y = s2})
  examples/tgrid.adl:47:1  Guarantee: x' != y' & x != y'
      | Guarantee({x' != y', x != y'})
  examples/tgrid.adl:31:12  Precondition of step[1][2]: y = 1
      | PRECOND: {y = A}
The game restricted to these obligations, with every assumption of the environment kept, is unrealizable; without any one of them it is realizable.
How the environment wins (the shortest play): it keeps the Goal at line 53 (y = 2) false for ever.
  state 1 (initial, Init at line 27): y = 0, x = 3
    the system idles
      - step[0][1]: the environment can answer with y = 1, x = 1 (leaveMiddle, outcome 1 of 2), which breaks the Guarantee at line 47 (x' != y' & x != y')
      - step[1][2]: not enabled here (the precondition of step[1][2] at line 31 (y = 1) is false)
      (6 other actions are not enabled here)
    then the environment moves: x = 1 (leaveMiddle, outcome 1 of 2)
  state 2: y = 0, x = 1
    the system idles
      - step[0][1]: the environment can answer with y = 1, x = 3 (backToMiddle), which breaks the Guarantee at line 47 (x' != y' & x != y')
      - step[1][2]: not enabled here (the precondition of step[1][2] at line 31 (y = 1) is false)
      (6 other actions are not enabled here)
    then the environment moves: x = 3 (backToMiddle)
  and the play is back in state 1: the environment can repeat this for ever, and the Goal at line 53 (y = 2) never holds.
The dilemma: on this cycle, every choice of the system either cannot be taken (the precondition of step[1][2] at line 31 (y = 1) is false), lets the environment break the Guarantee at line 47 (x' != y' & x != y'), or leaves the Goal at line 53 (y = 2) out of reach.
"""


def test_tgrid_without_fairness_exact_output():
    code, out, err = run("explain", "examples/tgrid.adl", "-D", "FAIR=0")
    assert code == 11, err
    assert out == TGRID_FAIR0


def test_json_shape():
    code, out, _ = run("explain", "examples/tgrid.adl", "-D", "FAIR=0", "--json")
    assert code == 11
    d = json.loads(out)
    assert {"file", "status", "cores", "minimal", "checks", "seconds"} <= set(d)
    assert d["file"] == "examples/tgrid.adl" and d["status"] == "unrealizable" and d["minimal"] is True
    assert d["checks"] == 11 and d["seconds"] > 0
    assert [{k: e[k] for k in ("kind", "line", "column", "text")} for e in d["cores"][0]] == [
        {"kind": "Goal", "line": 53, "column": 1, "text": "y = 2"},
        {"kind": "Guarantee", "line": 47, "column": 1, "text": "x' != y' & x != y'"},
        {"kind": "Precondition", "line": 31, "column": 12, "text": "y = 1"}]
    assert d["cores"][0][2]["name"] == "step[1][2]"
    play = d["details"]["play"]
    assert play["kind"] == "liveness" and play["loop_start"] == 0
    assert [(s["y"], s["x"]) for s in play["states"]] == [(0, 3), (0, 1)]


def test_all_cores_is_complete_on_tgrid():
    code, out, _ = run("explain", "examples/tgrid.adl", "-D", "FAIR=0", "--all", "--json")
    d = json.loads(out)
    assert code == 11 and d["complete"] is True and len(d["cores"]) == 1


def test_nothing_to_explain_exits_0():
    code, out, _ = run("explain", "examples/tgrid.adl", "--no-checks")
    assert code == 0 and out.startswith("examples/tgrid.adl: realizable: there is nothing to explain")
    code, out, _ = run("explain", "examples/vault.adl")
    assert code == 0 and "a plan exists: there is nothing to explain" in out
    assert "a plan of 13 step(s) reaches the Goal at line 52" in out


def test_errors_are_messages_with_their_exit_codes(tmp_path):
    code, _, err = run("explain", str(tmp_path / "absent.adl"))
    assert code == 33 and "absent.adl: error: no such file" in err and "Traceback" not in err
    bad = tmp_path / "bad.adl"
    bad.write_text("domain d\nvar x: bool\nGoal({y})\n")
    code, _, err = run("explain", str(bad))
    assert code == 33 and f"{bad}:3:7: error" in err
    code, _, err = run("explain", "examples/tgrid.adl", "-D", "FAIR=0", "--opt", "nope=1")
    assert code == 33 and "backend 'gr1' has no option 'nope'" in err
    code, _, err = run("explain", "examples/tgrid.adl", "--backend", "sat")
    assert code == 33 and "backend 'sat' does not explain" in err


def test_json_gives_every_input_its_record_in_order(tmp_path):
    """Regression: with --json an unreadable input printed no record (only its diagnostics)."""
    bad = tmp_path / "bad.adl"
    bad.write_text("domain d\nvar x: bool\nGoal({y})\n")
    code, out, err = run("explain", "examples/vault.adl", str(bad), str(tmp_path / "absent.adl"), "--json")
    recs = [json.loads(line) for line in out.splitlines()]
    assert [(r["file"].split("/")[-1], r["status"]) for r in recs] == [
        ("vault.adl", "plan"), ("bad.adl", "error"), ("absent.adl", "error")]
    assert (recs[1]["line"], recs[1]["column"]) == (3, 7) and recs[2]["message"] == "no such file"
    assert code == 33 and f"{bad}:3:7: error" in err


def test_the_time_limit_holds_for_the_whole_command():
    code, out, _ = run("explain", "examples/tgrid.adl", "-D", "FAIR=0", "--timeout", "0", "--json")
    d = json.loads(out)
    assert code == 23 and d["status"] == "timeout" and "time limit of 0 s" in d["details"]["reason"]


def test_explain_is_a_listed_command():
    code, out, _ = run("--help")
    assert code == 0 and "explain" in out

"""planners compare: the vault verdict, the JSON shape, failing and lying backends, reports."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from click.testing import CliRunner

from comparisons.cli import compare_command
from tests.compare_helpers import CROSSING, write_crossing
from tests.helpers import EXAMPLES

VAULT = str(EXAMPLES / "vault.adl")
DOUBLES = "tests.backends_double"


def run(*args: str) -> tuple[int, str]:
    result = CliRunner().invoke(compare_command, list(args), catch_exceptions=False)
    return result.exit_code, result.output


def run_json(*args: str) -> tuple[int, dict]:
    result = CliRunner().invoke(compare_command, [*args, "--json"], catch_exceptions=False)
    return result.exit_code, json.loads(result.stdout)


def test_vault_three_backends_agree_on_13_actions():
    code, out = run_json(VAULT)
    assert code == 0
    assert {"gr1", "sat", "goap"} <= set(out["results"])
    assert out["file"] == VAULT
    assert out["verdict"] == "equivalent"
    assert out["equivalence"]["optimum"] == 13
    assert all(c["holds"] for c in out["conditions"])
    assert [c["name"] for c in out["conditions"]][:3] == [
        "every action is SYS", "every precondition is a single clause", "every effect is a single clause"]
    for name in ("gr1", "sat", "goap"):
        r = out["results"][name]
        assert set(r) == {"file", "backend", "status", "plan", "length", "cost", "seconds", "optimal",
                          "details"}
        assert r["length"] == 13 and len(r["plan"]) == 13
        assert r["plan"][0] == "unDock" and r["plan"][-2:] == ["moveToDockingArea", "dock"]
        assert out["equivalence"]["plans"][name]["valid"] is True
    assert out["results"]["gr1"]["status"] == "realizable"
    assert out["results"]["sat"]["status"] == out["results"]["goap"]["status"] == "plan"
    assert out["simulation"] == {}
    assert out["simulation_note"].startswith("no simulation: the problem has no environment")


def test_vault_terminal_report():
    code, out = run(VAULT, "--backends", "gr1,sat,goap")
    assert code == 0
    assert "verdict: equivalent" in out
    assert ("valid plans (goap cost 13, the optimum; gr1 13 actions, the optimum; "
            "sat 13 actions, the optimum)") in out
    for name in ("gr1", "sat", "goap"):
        assert f"{name} plan (13 actions): unDock," in out


def test_failing_backends_are_reported_and_the_comparison_goes_on():
    backends = ",".join(["goap", f"crash={DOUBLES}:CrashingBackend", f"exit={DOUBLES}:ExitingBackend",
                         f"slow={DOUBLES}:SlowBackend", f"hog={DOUBLES}:MemoryHogBackend",
                         f"raise={DOUBLES}:RaisingBackend", f"missing={DOUBLES}:NoSuchBackend"])
    code, out = run_json(VAULT, "--backends", backends, "--timeout", "1", "--memory", "600M", "-j", "3")
    res = out["results"]
    assert list(res) == ["goap", "crash", "exit", "slow", "hog", "raise", "missing"]
    assert res["goap"]["status"] == "plan" and res["goap"]["length"] == 13
    assert res["crash"]["status"] == "error"
    assert res["crash"]["details"]["failure"] == "crash"
    assert res["crash"]["details"]["reason"] == "crashed (killed by SIGABRT); perhaps out of memory (limit 600 MB)"
    assert res["exit"]["details"]["reason"] == "crashed (exited with code 7 without a result)"
    assert res["slow"]["status"] == "timeout"
    assert res["slow"]["details"]["reason"] == "no answer within the time limit of 1 s (the worker was stopped)"
    # base.solve turns the MemoryError into a memout result inside the worker
    assert res["hog"]["status"] == "memout" and res["hog"]["details"]["reason"] == "out of memory"
    assert res["raise"]["details"]["reason"] == "ZeroDivisionError: the double divided by zero"
    assert res["missing"]["details"]["reason"].startswith("PlannersError: cannot import backend")
    # nobody disagreed, but only goap answered: one answer is no agreement (issue 11)
    assert out["verdict"] == "inconclusive"
    assert out["equivalence"]["summary"].startswith(
        "only goap answered; equivalence needs at least 2 answering backends")
    assert [u.split(":")[0] for u in out["equivalence"]["undecided"]] == [
        "crash", "exit", "slow", "hog", "raise", "missing"]
    assert code == 0


def test_disagreements_are_spelled_out():
    backends = ",".join(["goap", f"noplan={DOUBLES}:NoPlanBackend", f"reversed={DOUBLES}:ReversedPlanBackend",
                         f"longer={DOUBLES}:LongerPlanBackend"])
    code, out = run_json(VAULT, "--backends", backends)
    assert code == 1
    assert out["verdict"] == "not_equivalent"
    dis = out["equivalence"]["disagreements"]
    assert dis == [
        "noplan: no_plan, but a plan of 13 actions exists (reference breadth-first search)",
        "reversed: the plan is not valid: " + out["equivalence"]["plans"]["reversed"]["reason"],
        "longer: a plan of 15 actions claimed shortest, the optimum has 13",
    ]
    # the reversed plan starts with dock, whose precondition needs !docked
    assert out["equivalence"]["plans"]["reversed"]["reason"].startswith("step 1, dock: precondition false: docked is 1")
    assert out["results"]["longer"]["plan"][-2:] == ["unDock", "dock"]


def test_broken_conditions_give_not_applicable_with_their_source_lines(tmp_path: Path):
    path = write_crossing(tmp_path)
    code, out = run_json(str(path), "--backends", "goap", "--runs", "0")
    assert code == 0
    assert out["verdict"] == "not_applicable"
    lines = CROSSING.splitlines()
    conds = {c["name"]: c for c in out["conditions"]}
    env = conds["every action is SYS"]
    assert env["holds"] is False
    assert env["line"] == 1 + next(i for i, t in enumerate(lines) if t.startswith("Action(walk1"))
    assert env["source"] == lines[env["line"] - 1]
    fair = conds["no Fairness"]
    assert fair["holds"] is False and fair["source"] == "Fairness({o_x = 3})"
    assert conds["no inputs"] == {"name": "no inputs", "holds": True, "detail": "no input variables"}
    assert out["simulation_note"] == "no simulation (--runs 0)"


def test_simulation_json_shape(tmp_path: Path):
    path = write_crossing(tmp_path)
    code, out = run_json(str(path), "--backends", "gr1,goap", "--runs", "12", "--seed", "3")
    assert code == 0
    sim = out["simulation"]
    for name in ("gr1", "goap"):
        s = sim[name]
        assert {"runs", "goal_reached", "collisions", "interrupts", "spatial_steps", "time_steps",
                "witness"} <= set(s)
        assert s["runs"] == 12
    assert sim["gr1"]["collisions"] == 0 and sim["gr1"]["witness"] is None
    assert sim["gr1"]["goal_reached"] == 12
    assert sim["goap"]["collisions"] > 0
    w = sim["goap"]["witness"]
    assert w["kind"] == "collision" and w["length"] == 1 and w["source"] == "search"
    assert w["steps"] == [{"t": 0, "state": {"o_x": 1, "o_y": 1, "a_x": 2, "a_y": 0},
                           "actions": {"SYS": "moveNorth"}, "interrupt": False}]
    assert w["final_state"] == {"o_x": 2, "o_y": 1, "a_x": 2, "a_y": 1}
    assert w["broken"].startswith("!(a_x' = o_x' & a_y' = o_y')")


def test_exhaustive_on_a_small_vault():
    code, out = run_json(VAULT, "-D", "N=3", "--backends", "gr1,sat", "--exhaustive")
    assert code == 0 and out["verdict"] == "equivalent"
    e = out["exhaustive"]["gr1"]
    # 9 Booleans; from every state some plan reaches the goal (dock, charge, survey, dock again)
    assert (e["states"], e["winning"], e["plannable"], e["equal"], e["ok"]) == (512, 512, 512, True, True)
    assert e["lengths_checked"] == 200 and e["length_mismatches"] == []


def test_exhaustive_catches_a_wrong_winning_region():
    code, out = run_json(VAULT, "-D", "N=2", "--backends", f"gr1,shrunk={DOUBLES}:ShrunkRegionBackend",
                         "--exhaustive")
    assert out["exhaustive"]["gr1"]["ok"] is True
    shrunk = out["exhaustive"]["shrunk"]
    # 7 Booleans: 128 states, all winning; the double drops the smallest (everything false)
    assert (shrunk["states"], shrunk["winning"], shrunk["plannable"]) == (128, 127, 128)
    assert shrunk["only_plannable"] == [{v: 0 for v in shrunk["only_plannable"][0]}]
    assert out["verdict"] == "not_equivalent" and code == 1
    assert out["equivalence"]["disagreements"] == [
        "shrunk: the winning region has 127 states, but a plan exists from 128 (--exhaustive)"]


def test_markdown_report():
    code, out = run(VAULT, "--backends", "gr1,goap", "--markdown")
    assert code == 0
    assert out.startswith(f"# planners compare `{VAULT}`")
    assert "| backend | status | length |" in out
    assert "**Verdict: `equivalent`**" in out
    assert "| goap | plan | 13 | 13 |" in out


def test_plots_of_a_grid_problem(tmp_path: Path):
    path = write_crossing(tmp_path)
    out_dir = tmp_path / "plots"
    result = CliRunner().invoke(
        compare_command, [str(path), "--backends", "gr1,goap", "--runs", "5", "--plot", str(out_dir)])
    assert result.exit_code == 0
    names = sorted(p.name for p in out_dir.iterdir())
    assert names == ["crossing_goap_run.png", "crossing_goap_snapshots.png", "crossing_gr1_run.png",
                     "crossing_gr1_snapshots.png", "crossing_simulation.png"]
    assert all((out_dir / n).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" for n in names)


def test_agents_on_the_command_line(tmp_path: Path):
    path = write_crossing(tmp_path)
    code, out = run(str(path), "--backends", "goap", "--runs", "1", "--agent", "robot=a_x,nope")
    assert code == 33 and "has no variable 'nope'" in out


@pytest.mark.parametrize("args,message", [
    (("--backends", "gr1,nosuch"), "no backend named 'nosuch'"),
    (("--opt", "sat.solver"), "expected BACKEND.KEY=VALUE"),
    (("--opt", "nosuch.x=1"), "backend 'nosuch' is not in this comparison"),
    (("--memory", "lots"), "--memory: expected a memory size"),
    (("--json", "--markdown"), "cannot be combined"),
])
def test_usage_errors(args, message):
    code, out = run(VAULT, *args)
    assert code == 33 and message in out


@pytest.mark.parametrize("args,message", [
    (("--runs", "-5"), "Invalid value for '--runs': -5 is not in the range x>=0"),
    (("--timeout", "0"), "Invalid value for '--timeout'"),
    (("--jobs", "0"), "Invalid value for '-j' / '--jobs'"),
    (("--max-steps", "0"), "Invalid value for '--max-steps'"),
])
def test_bad_numbers_are_usage_errors_not_tracebacks(args, message):
    code, out = run(VAULT, *args)
    assert code == 2 and message in out and "Traceback" not in out


def test_compare_json_of_an_unreadable_file_is_an_error_record(tmp_path: Path):
    bad = tmp_path / "bad.adl"
    bad.write_text("var x: bool\nGoal({x &})\n")
    result = CliRunner().invoke(compare_command, [str(bad), "--json"], catch_exceptions=False)
    rec = json.loads(result.stdout)
    assert result.exit_code == 33
    assert (rec["status"], rec["file"], rec["line"], rec["column"]) == ("error", str(bad), 2, 10)
    assert rec["message"] == "syntax error: unexpected '}'"
    result = CliRunner().invoke(compare_command, [str(tmp_path / "absent.adl"), "--json"])
    rec = json.loads(result.stdout)
    assert (rec["status"], rec["message"], result.exit_code) == ("error", "no such file", 33)


def test_a_bad_option_value_is_refused_before_any_worker_starts():
    code, out = run(VAULT, "--opt", "gr1.reorder=sometimes")
    assert code == 33
    assert "option reorder='sometimes' of backend 'gr1': expected one of off, warmup, on" in out


def test_a_plugin_that_cannot_be_imported_is_contained_even_with_options():
    """Regression: options of a plugin whose import raises were checked in the parent, a traceback."""
    code, out = run_json(VAULT, "--backends", "goap,bad=tests.data.broken_plugin:Backend",
                         "--opt", "bad.x=1")
    assert out["results"]["goap"]["status"] == "plan"
    assert out["results"]["bad"]["status"] == "error"
    assert "cannot be imported" in out["results"]["bad"]["details"]["reason"]


def test_compare_answers_every_problem_named_one_record_each(tmp_path: Path):
    """Regression: several problems were refused as a whole ("compare takes one problem")."""
    bad = tmp_path / "bad.adl"
    bad.write_text("var x: bool\nGoal({x &})\n")
    result = CliRunner().invoke(compare_command, [str(VAULT), str(bad), str(tmp_path / "absent.adl"),
                                                  str(VAULT), "--json", "--backends", "goap,sat"])
    recs = [json.loads(line) for line in result.stdout.splitlines()]
    assert [r.get("verdict") or r["status"] for r in recs] == ["equivalent", "error", "error", "equivalent"]
    assert [Path(r["file"]).name for r in recs] == ["vault.adl", "bad.adl", "absent.adl", "vault.adl"]
    assert result.exit_code == 33                   # the largest code of the batch

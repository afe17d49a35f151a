"""``planners synthesize``, ``verify``, ``play`` and ``compare --controller``: messages and exit codes."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from click.testing import CliRunner

from planners.cli import main
from planners.runtime.explicit import explicit_header
from planners.runtime.fileformat import explicit_text, problem_block
from tests.helpers import EXAMPLES

TGRID = str(EXAMPLES / "tgrid.adl")
VAULT = str(EXAMPLES / "vault.adl")
DYNNAV = str(EXAMPLES / "dynamic_navigation.adl")


def run(*args: str, stdin: str | None = None) -> tuple[int, str, str]:
    r = CliRunner().invoke(main, list(args), input=stdin)
    return r.exit_code, r.stdout, r.stderr


def test_the_commands_are_registered() -> None:
    code, out, _ = run("--help")
    assert code == 0
    for name in ("synthesize", "verify", "play"):
        assert name in out


def test_synthesize_then_verify(tmp_path: Path) -> None:
    ctl = tmp_path / "tgrid.json"
    code, out, err = run("synthesize", TGRID, "-o", str(ctl))
    assert code == 0, err
    assert out.startswith(f"wrote {ctl}: explicit controller for {TGRID}: 7 states, 1 initial, SYS tags SYS "
                          f"(synthesized by gr1 in ")
    code, out, _ = run("verify", TGRID, str(ctl))
    assert code == 0
    assert out.splitlines()[1].startswith("verified: 7 reachable states of the controller, 10 transitions, "
                                          "1 initial state")
    code, out, _ = run("verify", TGRID, str(ctl), "--json")
    report = json.loads(out)
    assert report["verified"] is True and report["states"] == 7 and report["failures"] == []


def test_a_mutated_controller_is_rejected_with_a_play(tmp_path: Path) -> None:
    ctl = tmp_path / "tgrid.json"
    assert run("synthesize", TGRID, "-o", str(ctl))[0] == 0
    text = ctl.read_text()
    line = '{"id": 3, "values": [1, 3], "actions": ["step[1][2]"], "memory": 0, "next": [4, 5]}'
    assert line in text
    bad = tmp_path / "mutated.json"
    bad.write_text(text.replace(line, line.replace('"next": [4, 5]', '"next": [2, 5]')))
    code, out, _ = run("verify", TGRID, str(bad))
    assert code == 1
    lines = out.splitlines()
    assert lines[1].startswith("REJECTED: 1 impossible, 1 unanswered")
    assert lines[2] == ("unanswered: after y=1, x=3 the environment may move to y=2, x=1 (the assumptions allow "
                        "it), and the controller has no answer")
    assert lines[3:8] == ["counterexample play:",
                          "    0  y=0, x=3  |  SYS: idle  [state 0, goal 0]",
                          "    1  x=4  |  SYS: step[0][1]  [state 2, goal 0]",
                          "    2  y=1, x=3  |  SYS: step[1][2]  [state 3, goal 0]",
                          "    3  y=2, x=1  |  no answer to this input"]


def test_exit_codes(tmp_path: Path) -> None:
    code, _out, err = run("synthesize", TGRID, "-D", "FAIR=0", "-o", str(tmp_path / "x.json"))
    assert code == 11 and "unrealizable: there is no controller" in err and "defeated: Goal 1" in err
    code, _out, err = run("synthesize", TGRID, "--max-states", "3", "-o", str(tmp_path / "x.json"))
    assert code == 34
    assert "the explicit controller has more than 3 states (raise --max-states, or save it symbolically" in err
    code, _out, err = run("synthesize", TGRID, "--to", "python")
    assert code == 33 and "--to python needs -o FILE" in err
    code, _out, err = run("synthesize", str(tmp_path / "none.adl"))
    assert code == 33 and "none.adl: no such file" in err
    code, _out, err = run("synthesize", VAULT, "-b", "goap", "--to", "python", "-o", str(tmp_path / "v.py"))
    assert code == 34 and "only --to json (a replanning controller) is possible" in err
    code, _out, err = run("synthesize", DYNNAV, "--timeout", "0.5", "-o", str(tmp_path / "d.json"))
    assert code == 23 and "time limit of 0.5 s reached" in err
    ctl = tmp_path / "t.json"
    assert run("synthesize", TGRID, "-o", str(ctl))[0] == 0
    code, out, _ = run("verify", TGRID, str(ctl), "--max-states", "2")
    assert code == 12 and "nothing is proven" in out
    ctl.write_text(ctl.read_text().replace('"next": [1, 2]', '"next": [1, 9]'))
    code, _out, err = run("verify", TGRID, str(ctl))
    assert code == 33
    assert err.startswith(f"{ctl}:12:69: error: states[0].next: 9 is not a state (expected ids in 0..6)")
    code, _out, err = run("verify", VAULT, str(ctl))
    assert code == 33 and "this controller is not for" in err


def test_the_memory_limit_holds_for_the_whole_command(tmp_path: Path) -> None:
    import subprocess
    import sys

    planners = str(Path(sys.executable).parent / "planners")
    # case 4 needs about 100 MB (case 1, 30 MB, fits since CUDD no longer reserves its estimate at
    # the start); CUDD's refused allocation is a MemoryError or the worker's end, both out of memory
    case4 = str(EXAMPLES / "switching" / "case4.adl")
    proc = subprocess.run([planners, "synthesize", case4, "--memory", "40M", "-o", str(tmp_path / "c.json")],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 22, proc.stderr
    assert "planners: out of memory (--memory" in proc.stderr
    proc = subprocess.run([planners, "synthesize", TGRID, "--memory", "2G", "-o", str(tmp_path / "t.json")],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0 and proc.stdout.startswith(f"wrote {tmp_path / 't.json'}: explicit controller")


def test_the_other_targets(tmp_path: Path) -> None:
    code, out, err = run("synthesize", TGRID, "--to", "dot")
    assert code == 0 and out.startswith('digraph "tgrid" {') and "Graphviz DOT of the controller" in err
    code, out, _ = run("synthesize", TGRID, "-o", str(tmp_path / "tg.py"))
    assert code == 0 and "standalone Python controller" in out
    assert "def new_controller(recovery=\"stop\"):" in (tmp_path / "tg.py").read_text()
    code, out, _ = run("synthesize", TGRID, "--to", "symbolic", "-o", str(tmp_path / "tgs.json"))
    assert code == 0 and (tmp_path / "tgs.bdd.json").is_file()
    assert run("verify", TGRID, str(tmp_path / "tgs.json"))[0] == 0
    code, out, _ = run("synthesize", VAULT, "-b", "goap", "-o", str(tmp_path / "vg.json"))
    assert code == 0 and "replanning controller for" in out and "first plan of 13 steps" in out
    code, _out, err = run("verify", VAULT, str(tmp_path / "vg.json"))
    assert code == 34 and "replans at run time" in err


def test_play_as_the_environment_is_scripted() -> None:
    code, out, _ = run("play", TGRID, stdin="1\n2\n1\nx=1 y=1\n1\nq\n")
    assert code == 0
    assert "move> 1\n" in out and "controller: SYS: step[0][1]  (memory: 0)" in out
    assert "controller: SYS: step[1][2]" in out
    assert ("the controller refuses: the input breaks the assumptions: SYS did step[1][2], but its effect did "
            "not happen: y' = 2 is false (y' is 1)") in out
    assert "Goal 1: yes" in out and out.rstrip().endswith("played 4 steps")


def test_play_with_recovery_and_a_controller_file(tmp_path: Path) -> None:
    ctl = tmp_path / "tgrid.json"
    assert run("synthesize", TGRID, "-o", str(ctl))[0] == 0
    code, out, _ = run("play", TGRID, "--controller", str(ctl), "--recovery", "reenter", stdin="1\ny=1\nq\n")
    assert code == 0
    assert "re-entered the strategy after an assumption violation: " in out
    assert "controller: SYS: step[1][2]" in out


def test_play_as_the_system_against_the_counter_strategy() -> None:
    code, out, _ = run("play", TGRID, "-D", "FAIR=0", stdin="2\n")
    assert code == 0
    assert "is unrealizable: you play the system against the environment's counter-strategy" in out
    assert "    2. SYS: step[0][1]" in out
    assert "the environment wins: guarantee broken: x' != y' & x != y'" in out


def test_compare_runs_the_exported_controller(tmp_path: Path) -> None:
    ctl = tmp_path / "tg.json"
    assert run("synthesize", TGRID, "-o", str(ctl))[0] == 0
    code, out, err = run("compare", TGRID, "--backends", "goap", "--controller", str(ctl), "--runs", "30",
                         "--json")
    assert code == 0, err
    sim = json.loads(out)["simulation"]
    assert sim["tg.json"]["kind"] == "strategy" and sim["tg.json"]["collisions"] == 0
    assert sim["tg.json"]["goal_reached"] == 30 and sim["goap"]["collisions"] > 0


def test_compare_dynamic_navigation_controller_never_collides(dynnav, tmp_path: Path) -> None:
    ctl = tmp_path / "dn.json"
    problem = problem_block(dynnav.model, dynnav.source)
    ctl.write_text(explicit_text(explicit_header(dynnav.model, problem, {"backend": "gr1"}), dynnav.table))
    code, out, err = run("compare", DYNNAV, "--backends", "exported=planners.runtime.adapter:ControllerBackend",
                         "--opt", f"exported.file={ctl}", "--runs", "200", "--seed", "1", "--json")
    assert code == 0, err
    sim = json.loads(out)["simulation"]["exported"]
    assert (sim["runs"], sim["goal_reached"], sim["collisions"], sim["waits"]) == (200, 200, 0, 0)
    code, out, _ = run("verify", DYNNAV, str(ctl))
    assert code == 0 and "verified: " in out


@pytest.mark.slow
def test_case9_exported_controller_passes_verify(case9, tmp_path: Path) -> None:
    ctl = tmp_path / "case9.json"
    problem = problem_block(case9.model, case9.source)
    ctl.write_text(explicit_text(explicit_header(case9.model, problem, {"backend": "gr1"}), case9.table))
    code, out, _ = run("verify", str(case9.path), str(ctl))
    assert code == 0 and "verified: " in out


TWO_ROBOTS = """domain two
var a: 0..3
var b: 0..3
var wind: bool
Init({a = 0, b = 3})
Action(aUp, SYS_1, PRECOND: {a < 3} EFFECT: {a = a + 1})
Action(bDown, SYS_2, PRECOND: {b > 0} EFFECT: {b = b - 1})
Action(gust, ENV, PRECOND: TRUE EFFECT: {wind}, {!wind})
Guarantee({a' != b'})
Goal({a = 3, b = 0})
"""


def test_two_sys_tags_act_in_parallel(tmp_path: Path) -> None:
    from planners.runtime import load_controller

    problem = tmp_path / "two.adl"
    problem.write_text(TWO_ROBOTS)
    assert run("synthesize", str(problem), "-o", str(tmp_path / "two.json"))[0] == 0
    code, out, _ = run("verify", str(problem), str(tmp_path / "two.json"))
    assert code == 0 and "verified: 8 reachable states" in out
    ctl = load_controller(tmp_path / "two.json")
    step = ctl.step({"a": 0, "b": 3, "wind": 0})
    assert dict(step.actions) == {"SYS_1": "aUp", "SYS_2": "bDown"}
    assert dict(step.outputs) == {"act_SYS_1": 1, "act_SYS_2": 1}
    code, _out, err = run("synthesize", str(problem), "-b", "goap", "-o", str(tmp_path / "g.json"))
    assert code == 34 and "SYS tags" in err

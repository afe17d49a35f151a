"""FOND policies: what ``planners solve --policy`` writes, and the independent judge (``validate-policy``).

The judge (``planners.policy_check``) must reject a policy with a dead end, one with an open
state, one whose action does not apply, and a strong policy with a cycle, and accept the
policies the gr1 backend's FOND engine writes, in both formats.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from click.testing import CliRunner

from adlne.errors import LoadError
from adlne.limits import Deadline
from adlne.pddl import load_pddl
from planners.base import Status, solve
from planners.cli import main
from planners.policy_check import check_policy, read_policy_file
from planners.registry import get
from planners.runtime.policy import read_policy

DATA = Path(__file__).resolve().parent / "fond_data"
DOMAIN, PROBLEM = DATA / "mini-domain.pddl", DATA / "mini-p01.pddl"


@pytest.fixture(scope="module")
def model():
    return load_pddl(DOMAIN, PROBLEM)


def text_policy(tmp_path: Path, rules: list[tuple[str, str]], solution: str = "strong-cyclic") -> str:
    path = tmp_path / "policy.txt"
    body = "".join(f"If holds: {state}\nExecute: {action}\n\n" for state, action in rules)
    path.write_text(f"; planners FOND policy ({solution}) for test\n\n{body}", encoding="utf-8")
    return str(path)


def verdict(model, path: str, solution: str | None = None):
    rules, kind = read_policy_file(path, model)
    return check_policy(model, rules, solution or kind)


def test_the_retry_policy_is_strong_cyclic(model, tmp_path):
    v = verdict(model, text_policy(tmp_path, [("a", "go_b"), ("b", "try")]))
    assert v.valid and v.states == 2 and v.goal_states == 1
    assert v.text() == ("Policy valid (strong-cyclic): 2 states reachable under it, closed and proper; "
                        "1 goal states reached")


def test_a_strong_policy_with_a_cycle_is_rejected(model, tmp_path):
    v = verdict(model, text_policy(tmp_path, [("a", "go_b"), ("b", "try")]), "strong")
    assert not v.valid
    assert v.reason == "a cycle (a strong policy must be acyclic) in the state {b}"


def test_a_dead_end_is_rejected(model, tmp_path):
    v = verdict(model, text_policy(tmp_path, [("a", "go_b"), ("b", "back")]))
    assert not v.valid
    assert v.reason.startswith("dead end: no goal state is reachable under the policy in the state {")


def test_an_open_state_is_rejected(model, tmp_path):
    v = verdict(model, text_policy(tmp_path, [("a", "go_b")]))
    assert not v.valid
    assert v.reason == "open state: no rule for a state reachable under the policy in the state {b}"
    assert v.failing_state == ("b",)


def test_an_action_that_does_not_apply_is_rejected(model, tmp_path):
    v = verdict(model, text_policy(tmp_path, [("a", "try")]))
    assert v.reason == "the action try does not apply in the state {a}"


def test_a_fall_into_a_state_without_rule_is_an_open_state(model, tmp_path):
    v = verdict(model, text_policy(tmp_path, [("a", "fall")]))
    assert v.reason == "open state: no rule for a state reachable under the policy in the state {dead}"


def test_bad_text_policies_name_the_line(model, tmp_path):
    path = tmp_path / "bad.txt"
    path.write_text("If holds: a\nExecute: fly\n", encoding="utf-8")
    with pytest.raises(LoadError) as e:
        read_policy_file(str(path), model)
    assert e.value.diagnostics[0].format().startswith(f"{path}:2:10: error: 'fly' is not an action of")
    path.write_text("If holds: a zz\nExecute: go_b\n", encoding="utf-8")
    with pytest.raises(LoadError) as e:
        read_policy_file(str(path), model)
    assert f"{path}:1:13: error: 'zz' is not an atom of" in e.value.diagnostics[0].format()
    path.write_text("If holds: a\nExecute: go_b\nIf holds: a\nExecute: fall\n", encoding="utf-8")
    with pytest.raises(LoadError) as e:
        read_policy_file(str(path), model)
    assert "a second rule for the same state with another action" in e.value.diagnostics[0].format()


@pytest.mark.parametrize("suffix", [".txt", ".json"])
def test_solve_writes_a_policy_the_judge_accepts(tmp_path, suffix):
    path = tmp_path / f"policy{suffix}"
    result = CliRunner().invoke(main, ["solve", str(DOMAIN), str(PROBLEM), "--policy", str(path), "--json"])
    assert result.exit_code == 0, result.output
    record = json.loads(result.output.strip().splitlines()[-1])
    assert record["status"] == "realizable"
    assert record["details"]["policy_size"] == 2 and record["details"]["solution"] == "strong-cyclic"
    assert record["details"]["policy_file"] == str(path)
    out = CliRunner().invoke(main, ["validate-policy", str(DOMAIN), str(PROBLEM), str(path)])
    assert out.exit_code == 0 and out.output.startswith("Policy valid (strong-cyclic): 2 states"), out.output
    out = CliRunner().invoke(main, ["validate-policy", str(DOMAIN), str(PROBLEM), str(path), "--solution", "strong"])
    assert out.exit_code == 1 and "a cycle" in out.output


def test_the_json_policy_is_the_runtime_format(tmp_path, model):
    path = tmp_path / "policy.json"
    r = solve(get("gr1"), model, {"policy": str(path)}, deadline=30)
    assert r.status is Status.REALIZABLE
    _, table = read_policy(path, model)
    assert table.full                 # no atom of the mini problem is ever dead: its rules are full states
    states = {tuple(n for n, x in r.named if x): r.action_map() for r in table.rules}
    tag = model.sys_tags[0]
    assert states == {("a",): {tag: "go_b"}, ("b",): {tag: "try"}}
    assert json.loads(path.read_text())["solution"] == "strong-cyclic"


def test_strong_is_refused_with_the_proof_named(model):
    r = solve(get("gr1"), model, {"solution": "strong"}, deadline=30)
    assert r.status is Status.UNREALIZABLE
    assert r.details["reason"].startswith("no strong policy exists: the initial state is outside the strong "
                                          "fixpoint of the")


def test_validate_policy_input_errors_exit_33(tmp_path):
    out = CliRunner().invoke(main, ["validate-policy", str(DOMAIN), str(PROBLEM), str(tmp_path / "none.txt")])
    assert out.exit_code == 33 and "cannot read the file" in out.output
    out = CliRunner().invoke(main, ["validate-policy", str(DOMAIN)])
    assert out.exit_code == 33 and "expected DOMAIN PROBLEM POLICY" in out.output


def test_policy_flag_refuses_other_backends_and_several_inputs(tmp_path):
    out = CliRunner().invoke(main, ["solve", str(DOMAIN), str(PROBLEM), "-b", "goap", "--policy", "x.txt"])
    assert out.exit_code != 0 and "--policy: only the gr1 backend writes FOND policies" in out.output
    out = CliRunner().invoke(main, ["solve", str(DOMAIN), str(PROBLEM), str(DOMAIN), str(PROBLEM),
                                    "--policy", "x.txt"])
    assert out.exit_code != 0 and "--policy: one input at a time" in out.output


@pytest.mark.parametrize("suffix", [".txt", ".json"])
def test_full_state_rules_share_their_pairs_and_the_judge_keeps_no_full_state(tmp_path, model, suffix):
    """Regression (beam-walk p11 of the FOND suite: 8,191 full-state rules over 4,097 atoms took
    4 GB in the judge): every (variable, value) pair is one object across rules, and a full-state
    check rebuilds states from their keys instead of keeping them."""
    from planners.policy_check import _Judge

    path = tmp_path / f"policy{suffix}"
    assert solve(get("gr1"), model, {"policy": str(path)}, deadline=30).status is Status.REALIZABLE
    rules, kind = read_policy_file(str(path), model)
    a, b = rules.rules
    shared = {x for x in a.named} & {x for x in b.named}
    assert shared and all(any(x is y for y in b.named) for x in a.named if x in shared)
    judge = _Judge(model, rules, kind, Deadline.of(30))
    assert judge.explore() is None and judge.verdict().valid
    assert not judge.rep and len(judge.canon) == 3          # the two states and the goal state
    assert all(judge.canon[k] is k for succ in judge.edges.values() for k in succ)

"""Policies over partial states: the rules the FOND engine writes, the matching rule, and the judge.

``spare`` (tests/fond_data) has dead atoms: once the car has left the start, the spare there and
the start itself are never read again, so the states ``{at1, hasspare}`` (no flat tyre) and
``{at1}`` (a flat tyre changed) share one rule. The mini problem has none: its partial rules are
written by hand to test the matching rule (most atoms named wins; disagreeing winners are
ambiguous) and the three rejections (open state, dead end, strong cycle).
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from click.testing import CliRunner

from adlne.pddl import load_pddl
from adlne.fond.model import fond_task
from adlne.limits import Deadline
from planners.backends.gr1.fond.compiled import Compiled
from planners.backends.gr1.fond.explicit import ExplicitSearch, Solution
from planners.backends.gr1.fond.policy import MAX_POLICY_STATES, policy_states, write_policy
from planners.base import Status, solve
from planners.cli import main
from planners.policy_check import check_policy, read_policy_file
from planners.policy_live import Relevance
from planners.registry import get
from planners.runtime import ControllerError, PolicyController
from planners.runtime.policy import read_policy
from tests.helpers import SHARED, requires_shared

DATA = Path(__file__).resolve().parent / "fond_data"
SPARE = DATA / "spare-domain.pddl", DATA / "spare-p01.pddl"
MINI = DATA / "mini-domain.pddl", DATA / "mini-p01.pddl"

# (holds, not, action): the one strong-cyclic policy of spare, one rule per live class
SPARE_RULES = [("at0 spare0", "at1 at2 hasspare flat", "load"),
               ("at0 hasspare", "at1 at2 flat", "drive01"),
               ("at1", "at2 flat", "drive12"),
               ("at1 hasspare flat", "at2", "change")]


@pytest.fixture(scope="module")
def spare():
    return load_pddl(*SPARE)


@pytest.fixture(scope="module")
def mini():
    return load_pddl(*MINI)


def write(tmp_path: Path, rules, solution: str = "strong-cyclic", name: str = "policy.txt") -> str:
    path = tmp_path / name
    body = "".join(f"If holds: {h}\nIf not: {n}\nExecute: {a}\n\n" for h, n, a in rules)
    path.write_text(f"; planners FOND policy ({solution}) for test\n\n{body}", encoding="utf-8")
    return str(path)


def verdict(model, path: str, solution: str | None = None):
    rules, kind = read_policy_file(path, model)
    return check_policy(model, rules, solution or kind)


def test_the_relevance_analysis_of_spare(spare):
    rel = Relevance(spare)
    assert rel.exact
    assert rel.live({"at0": 1, "spare0": 1, "at1": 0, "at2": 0, "hasspare": 0, "flat": 0}) == \
        {"at0", "spare0", "at1", "at2", "hasspare", "flat"}
    # after the start: loading and driving from the start never fire again, changing only with a flat tyre
    assert rel.live({"at0": 0, "spare0": 0, "at1": 1, "at2": 0, "hasspare": 1, "flat": 0}) == {"at1", "flat", "at2"}
    assert rel.dead_in({"at1": 1, "hasspare": 1, "flat": 0, "at2": 0}) == ["hasspare"]


def _engine_rules(model, blind: bool, limit: int = MAX_POLICY_STATES):
    compiled = Compiled(fond_task(model, fair_outcomes=True))
    search = ExplicitSearch(compiled, Deadline(30), blind=blind)
    found = search.explore(1000, Deadline(30)) if blind else search.run()
    assert isinstance(found, Solution)
    return compiled, policy_states(search, found, Deadline(30), limit)


@pytest.mark.parametrize("suffix", [".txt", ".json"])
@pytest.mark.parametrize("blind", [False, True])
def test_the_engine_writes_one_rule_per_live_class(tmp_path, spare, suffix, blind):
    # the heuristic search keeps liveness (its nodes are the classes); the blind one gives it up, and
    # its 5 full states are written over classes when they may not be (limit 4): the same 4 rules
    compiled, rules = _engine_rules(spare, blind, limit=4 if blind else MAX_POLICY_STATES)
    path = tmp_path / f"policy{suffix}"
    write_policy(str(path), compiled, rules, spare, "strong-cyclic")
    table, kind = read_policy_file(str(path), spare)
    assert not table.full and kind == "strong-cyclic"
    got = {(" ".join(n for n, x in rule.named if x), " ".join(n for n, x in rule.named if not x),
            rule.action_map()["SYS"]) for rule in table.rules}
    order = [v.name for v in spare.variables]

    def canon(atoms: str) -> str:
        return " ".join(sorted(atoms.split(), key=order.index))

    assert got == {(canon(h), canon(n), a) for h, n, a in SPARE_RULES}
    v = check_policy(spare, table, "strong")
    assert v.valid and v.partial and v.states == 4 and v.rules == 4
    if suffix == ".json":
        doc = json.loads(path.read_text())
        assert doc["states"] == "partial" and set(doc["rules"][0]) == {"holds", "not", "action"}


def test_solve_writes_full_states_where_the_search_gave_liveness_up(tmp_path, spare):
    path = tmp_path / "policy.json"
    r = solve(get("gr1"), spare, {"policy": str(path)}, deadline=30)
    assert r.status is Status.REALIZABLE and r.details["phase"] == "blind" and r.details["policy_size"] == 5
    table, _ = read_policy_file(str(path), spare)
    assert table.full and check_policy(spare, table).states == 5


def test_a_partial_rule_covers_states_with_different_dead_atoms(tmp_path, spare):
    v = verdict(spare, write(tmp_path, SPARE_RULES))
    assert v.valid and v.states == 4 and v.goal_states == 1
    assert v.text() == ("Policy valid (strong-cyclic): 4 states reachable under it (full states up to their dead "
                        "atoms; 4 rules), closed and proper; 1 goal states reached")
    # the same policy over full states needs 5 rules: {at1, hasspare} and {at1} are two states
    full = tmp_path / "full.txt"
    full.write_text("If holds: at0 spare0\nExecute: load\nIf holds: at0 hasspare\nExecute: drive01\n"
                    "If holds: at1 hasspare\nExecute: drive12\nIf holds: at1 hasspare flat\nExecute: change\n"
                    "If holds: at1\nExecute: drive12\n", encoding="utf-8")
    v = verdict(spare, str(full))
    assert v.valid and not v.partial and v.states == 5
    # one full state of the class is enough for a runtime lookup of either
    _, table = read_policy(_json(tmp_path, spare, SPARE_RULES), spare)
    base = {"at0": 0, "spare0": 0, "at2": 0, "flat": 0, "at1": 1}
    assert table.actions_at({**base, "hasspare": 1}) == table.actions_at({**base, "hasspare": 0}) == {"SYS": "drive12"}


def test_a_rule_that_names_a_dead_atom_is_refused(tmp_path, spare):
    rules = SPARE_RULES[:2] + [("at1 hasspare", "at2 flat", "drive12")] + SPARE_RULES[3:]
    v = verdict(spare, write(tmp_path, rules))
    assert not v.valid
    assert v.reason == ("the rule at line 11 names hasspare, which is dead in its own partial state (no action "
                        "relaxed-reachable from it reads it, nor the Goal): a rule names live atoms only")


def test_a_rule_too_coarse_for_its_states_is_caught_where_it_fails(tmp_path, spare):
    # drive01 from the start without the spare: a flat tyre there is a dead end
    v = verdict(spare, write(tmp_path, [("at0", "flat", "drive01"), ("at1", "at2 flat", "drive12")]))
    assert v.reason == ("open state: no rule for a state reachable under the policy in the state "
                        "{at1, spare0, flat}")


def test_partial_policies_get_the_three_rejections(tmp_path, mini):
    v = verdict(mini, write(tmp_path, [("a", "", "go_b")]))
    assert v.reason == "open state: no rule for a state reachable under the policy in the state {b}"
    v = verdict(mini, write(tmp_path, [("a", "", "go_b"), ("b", "", "back")]))
    assert v.reason == "dead end: no goal state is reachable under the policy in the state {a}"
    v = verdict(mini, write(tmp_path, [("a", "", "go_b"), ("b", "", "try")]), "strong")
    assert v.reason == "a cycle (a strong policy must be acyclic) in the state {b}"
    v = verdict(mini, write(tmp_path, [("a", "", "go_b"), ("b", "", "try")]))
    assert v.valid and v.partial and v.states == 2


def test_the_rule_naming_the_most_atoms_wins(tmp_path, mini):
    # {b} matches both b rules: the one naming b and not-g (2 atoms) wins over b alone (1): back, a loop
    rules = [("a", "b g dead", "go_b"), ("b", "", "try"), ("b", "g", "back")]
    v = verdict(mini, write(tmp_path, rules))
    assert v.reason == "dead end: no goal state is reachable under the policy in the state {a}"


def test_overlapping_rules_with_different_actions_are_ambiguous(tmp_path, mini):
    rules = [("a", "b g dead", "go_b"), ("b", "", "try"), ("", "g", "back")]
    v = verdict(mini, write(tmp_path, rules))
    assert v.reason == ("ambiguous: the rules line 7 and line 11 match with different actions in the state {b}")
    path = _json(tmp_path, mini, rules)
    ctl = PolicyController.from_file(path, mini)
    assert ctl.step({"a": 1, "b": 0, "g": 0, "dead": 0}).actions == {"SYS": "go_b"}
    with pytest.raises(ControllerError, match=r"the policy is ambiguous in the state .*: the rules rules\[1\] and "
                                              r"rules\[2\] match it with different actions"):
        ctl.step({"a": 0, "b": 1, "g": 0, "dead": 0})


def _json(tmp_path: Path, model, rules) -> str:
    path = tmp_path / "policy.json"
    rows = [{"holds": h.split(), "not": n.split(), "action": a} for h, n, a in rules]
    path.write_text(json.dumps({"format": "planners-policy", "version": 1, "solution": "strong-cyclic",
                                "problem": {"file": model.file, "domain": model.domain}, "rules": rows}))
    return str(path)


def test_json_partial_rules_are_checked_and_bad_ones_named(tmp_path, spare):
    path = _json(tmp_path, spare, SPARE_RULES)
    out = CliRunner().invoke(main, ["validate-policy", str(SPARE[0]), str(SPARE[1]), path])
    assert out.exit_code == 0 and out.output.startswith("Policy valid (strong-cyclic): 4 states"), out.output
    doc = json.loads(Path(path).read_text())
    doc["rules"][0]["not"].append("at0")
    Path(path).write_text(json.dumps(doc))
    out = CliRunner().invoke(main, ["validate-policy", str(SPARE[0]), str(SPARE[1]), path])
    assert out.exit_code == 33 and "rules[0]: 'at0' is in both 'holds' and 'not'" in out.output, out.output


def test_text_partial_rules_name_the_line(tmp_path, spare):
    path = tmp_path / "bad.txt"
    path.write_text("If holds: at0\nIf not: at0\nExecute: load\n", encoding="utf-8")
    out = CliRunner().invoke(main, ["validate-policy", str(SPARE[0]), str(SPARE[1]), str(path)])
    assert out.exit_code == 33 and f"{path}:2:9: error: 'at0' is in both 'If holds:' and 'If not:'" in out.output
    path.write_text("If not: at0\nExecute: load\n", encoding="utf-8")
    out = CliRunner().invoke(main, ["validate-policy", str(SPARE[0]), str(SPARE[1]), str(path)])
    assert out.exit_code == 33 and f"{path}:1:1: error: 'If not:' without 'If holds:' before it" in out.output


def test_verify_and_the_runtime_read_partial_policies(tmp_path, spare):
    path = _json(tmp_path, spare, SPARE_RULES)
    out = CliRunner().invoke(main, ["verify", str(SPARE[0]), str(SPARE[1]), path])
    assert out.exit_code == 0 and "verified: 7 reachable states of the controller" in out.output, out.output
    ctl = PolicyController.from_file(path, spare)
    state = {"at0": 1, "spare0": 1, "at1": 0, "at2": 0, "hasspare": 0, "flat": 0}
    assert [ctl.step(s).actions["SYS"] for s in (state, {**state, "spare0": 0, "hasspare": 1},
                                                  {**state, "at0": 0, "spare0": 0, "at1": 1, "hasspare": 1})] == \
        ["load", "drive01", "drive12"]


@requires_shared
@pytest.mark.parametrize("instance", ["p05", "p08"])
def test_triangle_tireworld_policies_are_partial_and_checked(tmp_path, instance):
    # the full states reachable under these policies number more than 200,000 (p05), and the
    # dead spares multiply them further on; the rules are the live classes, checked as such
    root = SHARED / "benchmarks" / "external" / "fond-suite" / "triangle-tireworld"
    model = load_pddl(root / "domain.pddl", root / f"{instance}.pddl")
    path = tmp_path / "policy.txt"
    r = solve(get("gr1"), model, {"policy": str(path)}, deadline=120)
    assert r.status is Status.REALIZABLE
    assert r.details["policy_size"] == r.details["policy_nodes"] < 1000
    table, kind = read_policy_file(str(path), model)
    assert not table.full and len(table) == r.details["policy_size"]
    v = check_policy(model, table, kind)
    assert v.valid and v.partial and v.states == len(table)

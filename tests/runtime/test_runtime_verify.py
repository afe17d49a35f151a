"""The independent checker: exported controllers pass, broken ones are rejected with a counterexample play."""

from __future__ import annotations

from typing import Any

import pytest

from planners.runtime.verify import (TableExplorer, play_text, policy_explorer, report_text, symbolic_explorer,
                                     verify)


def _table(tgrid, values, choice, nxt, initial=(0,)) -> dict[str, Any]:
    t = dict(tgrid.table)
    t.update(values=tuple(values), choice=tuple((c,) for c in choice), memory=tuple(0 for _ in values),
             next=tuple(nxt), initial=tuple(initial))
    return t


def test_the_exported_tgrid_controller_is_verified(tgrid) -> None:
    report = verify(tgrid.model, TableExplorer(tgrid.table))
    assert report.ok and report.complete
    assert (report.nodes, report.transitions, report.initial) == (7, 10, 1)
    assert report.summary().startswith("verified: 7 reachable states of the controller, 10 transitions, "
                                       "1 initial state; every input the assumptions allow is answered")


def test_a_redirected_transition_is_rejected_with_a_play(tgrid) -> None:
    t = dict(tgrid.table)
    nxt = list(t["next"])
    assert nxt[3] == (4, 5)
    nxt[3] = (2, 5)                     # from (y=1, x=3) the answer to x'=1 now goes to state 2
    t["next"] = tuple(nxt)
    report = verify(tgrid.model, TableExplorer(t))
    assert not report.ok
    assert dict(report.counts) == {"unanswered": 1, "impossible": 1}
    first = report.failures[0]
    assert first.kind == "unanswered"
    assert first.message == ("after y=1, x=3 the environment may move to y=2, x=1 (the assumptions allow it), "
                             "and the controller has no answer")
    assert play_text(first.play).splitlines() == [
        "    0  y=0, x=3  |  SYS: idle  [state 0, goal 0]",
        "    1  x=4  |  SYS: step[0][1]  [state 2, goal 0]",
        "    2  y=1, x=3  |  SYS: step[1][2]  [state 3, goal 0]",
        "    3  y=2, x=1  |  no answer to this input",
    ]
    assert report.failures[1].kind == "impossible"
    assert "a move the environment cannot make there" in report.failures[1].message


def test_an_idle_robot_breaks_liveness_on_a_fair_cycle(tgrid) -> None:
    idle = _table(tgrid, [(0, 3), (0, 1), (0, 4)], [0, 0, 0], [(1, 2), (0,), (0,)])
    report = verify(tgrid.model, TableExplorer(idle))
    assert dict(report.counts) == {"liveness": 1}
    lasso = report.failures[0]
    assert lasso.message.startswith("a cycle that the environment can repeat for ever never visits Goal 1 "
                                    "(") and "every Fairness holds on it" in lasso.message
    assert play_text(lasso.play).splitlines() == [
        "    0  y=0, x=3  |  SYS: idle  [state 0, goal 0]  <- the cycle starts here",
        "    1  x=4  |  SYS: idle  [state 2, goal 0]",
        "  ...  back to step 0, for ever",
    ]


def test_an_unfair_cycle_is_no_counterexample(tgrid) -> None:
    """The robot waits at s0 while the obstacle shuttles s3, s1: fine, as Fairness (x = s4) never holds there."""
    waits = _table(tgrid, [(0, 3), (0, 1)], [0, 0], [(1,), (0,)])
    report = verify(tgrid.model, TableExplorer(waits))
    assert "liveness" not in report.counts
    assert dict(report.counts) == {"unanswered": 1}, "x' = 4 from the start is not answered"


def test_a_collision_and_a_disabled_action_are_found(tgrid) -> None:
    rash = _table(tgrid, [(0, 3), (1, 1), (1, 4), (1, 3)], [1, 0, 0, 0], [(1, 2), (3,), (3,), (1, 2)])
    report = verify(tgrid.model, TableExplorer(rash))
    guarantee = next(f for f in report.failures if f.kind == "guarantee")
    assert guarantee.message.startswith("guarantee broken: x' != y' & x != y' (Guarantee at ")
    assert guarantee.message.endswith("; x' is 1, y' is 1, x is 3)")
    assert play_text(guarantee.play).splitlines()[-1] == \
        "    1  y=1, x=1  |  guarantee broken: " + guarantee.message[len("guarantee broken: "):]
    wrong = _table(tgrid, [(0, 3)], [3], [()])
    report = verify(tgrid.model, TableExplorer(wrong))
    assert report.failures[0].message == "SYS chooses step[1][2], which is not enabled here: y is 0, not 1"


def test_an_initial_state_without_answer(tgrid) -> None:
    none = _table(tgrid, [(0, 1)], [0], [()], initial=(0,))
    report = verify(tgrid.model, TableExplorer(none))
    assert report.failures[0].kind == "initial"
    assert report.failures[0].message == "the initial state y=0, x=3 (allowed by Init) has no answer"
    assert "initial" in report_text(report)


def test_a_positional_policy_and_a_symbolic_strategy_verify(tgrid, tmp_path) -> None:
    t = tgrid.table
    policy = {values: {"SYS": t["actions"]["SYS"][c[0]]} for values, c in zip(t["values"], t["choice"])}
    assert verify(tgrid.model, policy_explorer(tgrid.model, policy)).ok
    from planners.backends.gr1.symbolic_io import load_symbolic, save_symbolic

    varmap = save_symbolic(tgrid.strategy, tmp_path / "s.json")
    report = verify(tgrid.model, symbolic_explorer(load_symbolic(tmp_path / "s.json", varmap)))
    assert report.ok and report.nodes == 7


def test_the_state_limit_gives_an_incomplete_verdict(tgrid) -> None:
    report = verify(tgrid.model, TableExplorer(tgrid.table), max_states=3)
    assert not report.ok and not report.complete
    assert "nothing is proven" in report_text(report)


def test_dynamic_navigation_controller_is_verified(dynnav) -> None:
    report = verify(dynnav.model, TableExplorer(dynnav.table))
    assert report.ok, report_text(report)
    assert report.nodes == len(dynnav.table["values"]) and report.initial == 27


@pytest.mark.slow
def test_switching_case9_controller_is_verified(case9) -> None:
    report = verify(case9.model, TableExplorer(case9.table))
    assert report.ok, report_text(report)
    assert report.nodes == len(case9.table["values"])


def test_a_memory_entered_with_other_actions_is_checked_again(tgrid) -> None:
    """Regression: nodes were keyed by (state, memory), so a controller that starts idle at the
    initial state with memory "B" and, back there in memory "B", answers a disabled action had
    that answer never checked (found merging minimised Mealy machines)."""
    from planners.runtime.verify import RuntimeExplorer

    t = TableExplorer(tgrid.table)
    start_values = tgrid.table["values"][tgrid.table["initial"][0]]
    tag = tgrid.table["tags"][0]

    def first(state):
        return ({tag: None}, "B") if tuple(state[n] for n in t.names) == start_values else None

    def after(memory, state):
        back = tuple(state[n] for n in t.names) == start_values
        return ({tag: "step[1][2]" if back else None}, "B")

    report = verify(tgrid.model, RuntimeExplorer(first, after))
    disabled = [f for f in report.failures if f.kind == "disabled"]
    assert disabled and disabled[0].message == \
        "SYS chooses step[1][2], which is not enabled here: y is 0, not 1"

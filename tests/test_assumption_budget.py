"""The assumption checks that ``solve`` and ``check`` run after an answer keep to their budget.

They run in a forked worker (``planners.bounded``): a backend call that ignores its deadline (a
single long CUDD operation did, on the vault's Slugs export at N >= 40) is stopped with the worker,
and the answer before it stands. Regression test for that overrun.
"""

from __future__ import annotations

import time
from pathlib import Path

from adlne.load import load_file as load
from adlne.limits import Deadline
from planners.backends.gr1 import GR1Backend
from planners.explain.hooks import assumption_warnings

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


class DeafGR1(GR1Backend):
    """The gr1 backend whose assumption checks never look at their deadline."""

    def check_assumptions(self, problem, options=None, deadline=None):
        time.sleep(60)
        return ()


def test_checks_that_ignore_their_deadline_are_stopped_at_the_budget():
    model = load(EXAMPLES / "tgrid.adl")
    start = time.perf_counter()
    found, note = assumption_warnings(model, Deadline(1.0), DeafGR1())
    assert time.perf_counter() - start < 15
    assert found == ()
    assert note == "assumption checks (well-separation, vacuity) not finished within 1 s"


def test_checks_within_budget_give_the_backend_findings():
    model = load(Path(__file__).resolve().parent / "explain_cases" / "vacuous.adl")
    found, note = assumption_warnings(model, Deadline(30.0), GR1Backend())
    assert note == "" and len(found) == 5
    assert found == GR1Backend().check_assumptions(model, None, Deadline(30.0))


def test_solve_gives_the_checks_twice_the_answer_time_within_bounds():
    from planners.explain.hooks import solve_check_seconds

    assert solve_check_seconds(0.01) == 1.0
    assert solve_check_seconds(1.5) == 3.0
    assert solve_check_seconds(60.0) == 10.0

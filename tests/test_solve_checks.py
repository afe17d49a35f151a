"""The assumption checks of ``planners solve`` started beside the synthesis (``planners.runner.Background``).

When a core is idle (``planners.batch.idle_core``, made True or False here) they must give what
the checks run after the answer give (``planners.explain.hooks``), keep to the same budget after
the answer, and be stopped unread when the answer is not decided.
"""

from __future__ import annotations

import os
import time
from pathlib import Path

import pytest

from adlne.errors import PlannersError
from adlne.limits import Deadline
from adlne.load import load_file
from planners.backends.gr1 import GR1Backend
from planners.base import Result, Status
from planners import batch
from planners.batch import solve_input
from planners.explain.hooks import assumption_warnings, finding_text
from planners.runner import Background, Failure, Task, run_tasks
from tests import compare_helpers as h

VACUOUS = Path(__file__).resolve().parent / "explain_cases" / "vacuous.adl"


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    return True


def test_background_gives_a_value_or_is_stopped_at_its_time():
    job = Background(Task("two", h.double, (4,)))
    assert job.outcome().value == 8
    slow = Background(Task("slow", h.sleep_forever))
    pid = slow._running.process.pid
    start = time.perf_counter()
    out = slow.outcome(until=start + 0.3)
    assert out.failure is Failure.TIMEOUT and time.perf_counter() - start < 5
    assert not _alive(pid)


def test_background_stop_ends_a_running_worker():
    slow = Background(Task("slow", h.sleep_forever))
    pid = slow._running.process.pid
    slow.stop()
    slow.stop()                                    # twice: nothing left to stop
    assert not _alive(pid)


@pytest.fixture(params=[True, False], ids=["beside", "after"])
def idle(request, monkeypatch):
    """Both ways of running the checks: beside the synthesis (a core idle) and after it."""
    monkeypatch.setattr(batch, "idle_core", lambda: request.param)
    return request.param


def test_idle_core_reads_the_running_count():
    assert batch.idle_core() in (True, False)
    if len(os.sched_getaffinity(0)) < 2:
        assert batch.idle_core() is False


def test_no_checks_beside_the_answer_under_a_memory_limit(monkeypatch):
    """Regression: under ``--memory`` each worker gets the limit, so two at once could use twice it."""
    outcome = run_tasks([Task("limited", _memory_limited, (), 30.0, 2048)], 1)["limited"]
    assert outcome.ok and outcome.value is True
    assert batch.memory_limited() is False            # this test process has no limit
    monkeypatch.setattr(batch, "runnable_tasks", lambda: 1)
    if len(os.sched_getaffinity(0)) >= 2:
        assert batch.idle_core() is True              # a core idle and no limit: beside
    monkeypatch.setattr(batch, "memory_limited", lambda: True)
    assert batch.idle_core() is False


def test_checks_beside_the_answer_find_what_the_checks_after_it_find(idle):
    payload = solve_input((str(VACUOUS),), GR1Backend(), {}, {}, Deadline(60.0))
    found, note = assumption_warnings(load_file(VACUOUS), Deadline(30.0), GR1Backend())
    assert note == "" and len(found) == 5
    assert payload["warnings"] == [finding_text(f) for f in found]
    assert payload["result"]["details"]["findings"] == [f.to_json() for f in found]
    assert "assumption_checks" not in payload["result"]["details"]


class OrderSeen(GR1Backend):
    """gr1 whose assumption checks fail unless they start from the order its answer's fixpoint ended with."""

    def check_assumptions(self, problem, options=None, deadline=None):
        answered = self._answered
        if answered is None or answered[0] is not problem or not answered[1]:
            raise PlannersError("the checks did not get the order of the answer's fixpoint")
        return super().check_assumptions(problem, options, deadline)


def test_checks_beside_a_sifted_fixpoint_start_again_from_its_order(idle):
    """fastslow_ICRA sifts: the checks forked at load (static order) start again at its fixpoint."""
    path = SLUGS / "fastslow" / "fastslow_ICRA.slugsin"
    if not path.is_file():
        pytest.skip(f"{path} absent (../shared not mounted)")
    backend = OrderSeen()
    payload = solve_input((str(path),), backend, {}, {}, Deadline(120.0))
    details = payload["result"]["details"]
    assert payload["result"]["status"] == "realizable"
    assert "assumption_checks" not in details and len(details["findings"]) == 33
    assert backend._after_fixpoint is None                  # no call left for a later synthesis


def test_checks_beside_an_unsifted_fixpoint_go_on_from_the_static_order(monkeypatch):
    """vacuous.adl never sifts: the checks forked at load are the ones read (no second start)."""
    monkeypatch.setattr(batch, "idle_core", lambda: True)
    starts: list[float] = []
    start = batch.Checks.start
    monkeypatch.setattr(batch.Checks, "start", lambda self: (starts.append(time.perf_counter()), start(self)))
    payload = solve_input((str(VACUOUS),), GR1Backend(), {}, {}, Deadline(60.0))
    assert len(payload["result"]["details"]["findings"]) == 5 and len(starts) == 1


class SlowChecks(GR1Backend):
    """gr1 whose assumption checks never end (and never look at their deadline)."""

    def check_assumptions(self, problem, options=None, deadline=None):
        time.sleep(60)
        return ()


class Undecided(SlowChecks):
    """gr1 that gives up on every model, with checks that never end."""

    def _solve(self, model, options, deadline):
        return Result(Status.UNSUPPORTED, self.name, details={"reason": "not today"})


def test_checks_that_overrun_get_the_budget_after_the_answer_and_say_so(idle):
    start = time.perf_counter()
    payload = solve_input((str(VACUOUS),), SlowChecks(), {}, {}, Deadline(60.0))
    took = time.perf_counter() - start
    assert payload["result"]["status"] == "unrealizable"      # vacuous.adl's answer (decided: the checks count)
    note = payload["result"]["details"]["assumption_checks"]
    assert note.startswith("assumption checks (well-separation, vacuity) not finished within ")
    within = float(note.rsplit(" ", 2)[1])
    assert 1.0 <= within <= took + 0.1 and took < 10     # 1 s after the answer (solve_check_seconds' least)
    assert within > 1.0 if idle else within == 1.0       # beside: the answer's time and the 1 s after it


def test_an_undecided_answer_stops_the_checks_unread(idle):
    start = time.perf_counter()
    payload = solve_input((str(VACUOUS),), Undecided(), {}, {}, Deadline(60.0))
    assert payload["result"]["status"] == "unsupported"
    assert payload["warnings"] == [] and "assumption_checks" not in payload["result"]["details"]
    assert time.perf_counter() - start < 5


def test_a_manager_declares_in_the_levels_it_was_given_and_picks_the_same_least_assignment():
    from planners.bdd.manager import Manager

    plain, given = Manager("cudd"), Manager("cudd", levels={"c": 0, "a": 1, "b": 2})
    for m in (plain, given):
        m.declare(["a", "b", "c"])
    assert plain.levels() == {"a": 0, "b": 1, "c": 2} and given.levels() == {"c": 0, "a": 1, "b": 2}
    for m in (plain, given):
        u = (m.var("a") | m.var("c")) & ~m.var("b")
        assert m.pick_least(u, ["a", "b", "c"]) == {"a": False, "b": False, "c": True}
        assert m.pick_least(u, ["c", "b", "a"]) == {"c": False, "b": False, "a": True}
        assert m.pick_least(m.false, ["a"]) is None
    partial = Manager("cudd", levels={"z": 0})
    partial.declare(["a", "b"])                  # the levels do not name them: declaration order
    assert partial.levels() == {"a": 0, "b": 1}


SLUGS = Path(__file__).resolve().parents[2] / "shared" / "benchmarks" / "external" / "slugs"


def test_checks_after_a_sifted_answer_start_from_its_order_and_find_the_same():
    """fastslow_ICRA sifts (over 20k live nodes): its checks in the answer's final order, unsifted, find the same."""
    path = SLUGS / "fastslow" / "fastslow_ICRA.slugsin"
    if not path.is_file():
        pytest.skip(f"{path} absent (../shared not mounted)")
    from adlne.slugs import read_slugs_file
    from planners.backends.gr1.separation import assumption_findings
    from planners.base import parse_options

    spec = read_slugs_file(path)
    backend = GR1Backend()
    assert backend.solve_spec(spec, {}, Deadline(120.0)).status is Status.REALIZABLE
    problem, levels = backend._answered
    assert problem is spec and levels
    opts = parse_options(backend, {})
    ordered = assumption_findings(spec, opts, Deadline(120.0), levels)
    assert len(ordered) == 33
    assert ordered == assumption_findings(spec, opts, Deadline(120.0))
    assert backend.check_assumptions(spec, {}, Deadline(120.0)) == ordered



def _memory_limited(progress) -> bool:
    return batch.memory_limited()

"""The search's fixpoint as it runs (``nu Z`` from the last ``W``, ranks compiled) against a fresh
one (``nu Z`` from every node, ranks by levels) at every step of real searches: the same W, ranks
and moves, so the speed-ups change nothing the search decides."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from adlne.fond.model import fond_task
from adlne.limits import Deadline
from adlne.pddl import load_pddl
from planners.backends.gr1.fond.compiled import Compiled
from planners.backends.gr1.fond.explicit import FRONTIER, GOAL, ExplicitSearch, Solution
from tests.helpers import SHARED

DATA = Path(__file__).parent / "fond_data"
SUITE = SHARED / "benchmarks" / "external" / "fond-suite"


class Checked(ExplicitSearch):
    """A search whose every fixpoint is recomputed from scratch and compared."""

    checked = 0
    narrowed = 0     # fixpoints whose start from the last W left some node out

    def fixpoint(self):
        last = self._winning
        self.fixpoint_seconds = 10.0                   # compiled ranks
        w, rank, best = super().fixpoint()
        if last is not None and not last.all():
            self.narrowed += 1
        self._winning, self.fixpoint_seconds = None, 0.0   # from every node, by levels
        fresh_w, fresh_rank, fresh_best = super().fixpoint()
        self._winning = w
        assert np.array_equal(w, fresh_w)
        assert np.array_equal(rank, fresh_rank)
        assert np.array_equal(best, fresh_best)
        g = self.g                                     # the mirror of kinds and source ranks
        kind = np.array(g.kind)
        source = np.where(kind == GOAL, 0.0, np.where(kind == FRONTIER, self.frontier_rank + np.array(g.h), np.inf))
        assert np.array_equal(self._kinds, kind) and np.array_equal(self._sources, source)
        self.checked += 1
        return w, rank, best


def _search(domain: Path, problem: Path, strong: bool = False) -> Checked:
    model = load_pddl(domain, problem)
    task = fond_task(model, adversarial=strong, fair_outcomes=not strong)
    search = Checked(Compiled(task), Deadline(120), strong=strong)
    search.found = search.run()
    return search


@pytest.mark.parametrize("strong", [False, True], ids=["strong-cyclic", "strong"])
def test_the_spare_tyre_fixpoints_agree(strong):
    s = _search(DATA / "spare-domain.pddl", DATA / "spare-p01.pddl", strong)
    assert s.checked >= 1
    assert isinstance(s.found, Solution)     # load the spare first: then even a strong plan exists


@pytest.mark.skipif(not SUITE.is_dir(), reason="../shared/benchmarks/external/fond-suite is absent")
@pytest.mark.parametrize("domain, problem, solved", [
    ("spiky-tireworld", "p01", True),           # hundreds of fixpoints, dead ends found on the way
    ("triangle-tireworld", "p04", True),
    ("first-responders-ipc08", "p37", True),
])
def test_suite_searches_fixpoints_agree(domain, problem, solved):
    d = SUITE / domain
    s = _search(d / "domain.pddl", d / f"{problem}.pddl")
    assert isinstance(s.found, Solution) is solved
    assert s.checked == s.stats.fixpoints // 2 >= 1
    if domain == "spiky-tireworld":
        assert s.narrowed > 0        # the start from the last W was used (it left losers out)

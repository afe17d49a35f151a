"""LM-cut on the initial state of every STRIPS and ipc-costs task, against Fast Downward's value.

Fast Downward's ``astar(lmcut())`` values are recorded by ``python -m benchmarks.lmcut_fd`` in
``benchmarks/results/lmcut_fd.json``. Our LM-cut selects cuts as Fast Downward does (the
justification graph's supporter edges, ``LMCut.find_cut``), which pyperplan's does not. The values
still differ on some tasks (``DIFFERENT``: ours, Fast Downward's); the list pins them, so any
change shows, and the other tasks must agree exactly.

Why they differ (round 4): a line-by-line transcription of Fast Downward's
``lm_cut_landmarks.cc`` (release 24.06, the one the ``up-fast-downward`` build script names; the binary reports
revision 7ea275526, not a commit of ``aibasel/downward``), run on
Fast Downward's own translator output, gives 10, 8, 11, 13, 15 on strips/elevators/task01-05
and 11 on zenotravel/task05; the binary prints 13, 8, 13, 12, 18, 11, we give 10, 7, 11, 10,
14, 10. Ties among supporters follow the order of facts and operators (ours is not the
translator's), and the binary also differs from its published algorithm: on
``benchmarks.lmcut_fd.PROBE`` (four operators) that algorithm gives 2 in every order of
operators, goals and effects (by hand below), the binary 3 in every order. So the list is not
closed by reordering our task.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from adlne.grounding import ground
from adlne.pddl import load_pddl
from benchmarks.lmcut_fd import RESULTS, tasks
from planners.backends.goap import heuristics as H
from planners.backends.goap.bitset import BitTask
from tests.helpers import requires_shared

DIFFERENT = {
    "strips/elevators/task01": (10, 13), "strips/elevators/task02": (7, 8),
    "strips/elevators/task03": (11, 13), "strips/elevators/task04": (10, 12),
    "strips/elevators/task05": (14, 18), "strips/zenotravel/task05": (10, 11),
    "ipc-costs/elevators-opt08-strips/p01": (28, 25), "ipc-costs/elevators-opt08-strips/p03": (25, 31),
    "ipc-costs/elevators-opt08-strips/p05": (37, 31), "ipc-costs/elevators-opt08-strips/p07": (26, 29),
    "ipc-costs/elevators-opt08-strips/p09": (38, 37), "ipc-costs/pegsol-08-strips/p05": (1, 2),
    "ipc-costs/scanalyzer-08-strips/p03": (19, 22), "ipc-costs/scanalyzer-08-strips/p02": (19, 20),
    "ipc-costs/sokoban-opt08-strips/p14": (11, 10), "ipc-costs/transport-opt08-strips/p22": (301, 274),
    "ipc-costs/woodworking-opt08-strips/p22": (155, 145),
    "ipc-costs/woodworking-opt08-strips/p12": (195, 205),
}


def recorded() -> dict[str, int]:
    return json.loads(Path(RESULTS).read_text(encoding="utf-8"))


@requires_shared
@pytest.mark.parametrize("name, domain, problem", [pytest.param(*t, id=t[0]) for t in tasks()])
def test_initial_lmcut_value_against_fast_downward(name, domain, problem):
    fd = recorded()[name]
    bt = BitTask.of(ground(load_pddl(domain, problem), relevance=True))
    ours = H.LMCut(bt, kernel="python")(bt.initial)
    assert H.LMCut(bt, kernel="numba")(bt.initial) == ours
    if name in DIFFERENT:
        assert (ours, fd) == DIFFERENT[name]
    else:
        assert ours == fd


def test_probe_value_is_that_of_the_published_algorithm(tmp_path):
    """Round 1 cuts {a0, a1}; h_max(f0) falls from 2 to 1, a tie with f1 and f2, and the goal
    keeps f0 as its supporter (only a strictly costlier precondition replaces it), so round 2
    cuts {a2, a3}: LM-cut 2 (Fast Downward's binary: 3), in both evaluations."""
    from benchmarks.lmcut_fd import PROBE

    (tmp_path / "d.pddl").write_text(PROBE[0], encoding="utf-8")
    (tmp_path / "p.pddl").write_text(PROBE[1], encoding="utf-8")
    bt = BitTask.of(ground(load_pddl(tmp_path / "d.pddl", tmp_path / "p.pddl"), relevance=True))
    lm = H.LMCut(bt, kernel="python")
    value, landmarks = lm.landmarks(bt.initial)
    assert value == 2
    assert [len(ops) for _, ops in landmarks] == [2, 2]
    assert H.LMCut(bt, kernel="numba")(bt.initial) == 2

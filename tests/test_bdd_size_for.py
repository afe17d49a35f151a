"""``Manager.size_for``: a big specification's CUDD starts with the whole memory estimate (issue 17)."""

from __future__ import annotations

import warnings

import pytest

import planners.bdd.manager as manager_mod
from planners.bdd.manager import LARGE_VARIABLES, START_MEMORY, Manager
from planners.backends.gr1.encoding import Encoding
from adlne.load import load_text
from adlne.translate_gr1 import to_gr1

pytest.importorskip("dd.cudd")      # a third-party package; the autoref fallback has no tables to size


def _memory(mgr: Manager) -> float:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return float(mgr.bdd.statistics()["mem"])


def test_a_small_specification_keeps_the_small_start():
    mgr = Manager("cudd")
    before = mgr.bdd
    assert mgr.size_for(LARGE_VARIABLES - 1) is False and mgr.bdd is before


def test_a_large_one_restarts_with_the_whole_estimate_and_keeps_the_loose_limit():
    mgr = Manager("cudd")
    loose = mgr.bdd.configure()["loose_up_to"]
    assert mgr.size_for(LARGE_VARIABLES) is True
    assert mgr.bdd.configure()["loose_up_to"] == loose == manager_mod.DEFAULT_MEMORY // 160
    assert mgr.bdd.configure()["reordering"] is False
    mgr.declare(["a", "b"])
    u = mgr.var("a") & ~mgr.var("b")
    assert u != mgr.false and (u | ~u) == mgr.true and mgr.false == ~mgr.true


def test_nothing_changes_once_variables_are_declared_or_for_a_small_estimate():
    mgr = Manager("cudd")
    mgr.declare(["a"])
    before = mgr.bdd
    assert mgr.size_for(10 * LARGE_VARIABLES) is False and mgr.bdd is before
    small = Manager("cudd", memory_bytes=START_MEMORY)
    assert small.size_for(10 * LARGE_VARIABLES) is False


def test_the_encoding_sizes_its_manager_by_its_bits():
    text = "domain d\nconst N = 5\nvar f[1..N]: bool\nInit({forall X in 1..N: !f[X]})\n" \
           "Action(set[X], SYS, PRECOND: {!f[X]} EFFECT: {f[X]}) s.t. X in 1..N\n" \
           "Goal({forall X in 1..N: f[X]})\n"
    for n, big in ((5, False), (70, True)):
        mgr = Manager("cudd")
        small_start = _memory(mgr)
        enc = Encoding(to_gr1(load_text(text, defines={"N": n})), mgr)
        assert (2 * len(enc.cur_bits) >= LARGE_VARIABLES) is big
        assert (_memory(mgr) > 2 * small_start) is big

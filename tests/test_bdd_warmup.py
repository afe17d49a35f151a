"""The BDD manager's reordering warm-up: a first sift that gains little ends it, and the fixpoint ends it."""

from __future__ import annotations

import pytest

import planners.bdd.manager as manager_mod
from planners.bdd.manager import Manager


def _started(monkeypatch: pytest.MonkeyPatch, min_gain: float) -> Manager:
    """A warm-up manager whose warm-up starts at its first check (no node threshold)."""
    monkeypatch.setattr(manager_mod, "WARMUP_NODES", 0)
    mgr = Manager("cudd", "warmup")
    names = [n for k in range(4) for n in (f"x{k}", f"x{k}'")]
    mgr.declare(names)
    u = mgr.var("x0") & mgr.var("x1'") | mgr.var("x2") & mgr.var("x3'")
    mgr.start_reordering({f"x{k}": f"x{k}'" for k in range(4)}, min_gain=min_gain)
    for _ in range(4):                      # the first check comes at the 4th product
        mgr.tick()
    assert u != mgr.false
    return mgr


def test_a_first_sift_that_gains_little_ends_the_warm_up(monkeypatch):
    mgr = _started(monkeypatch, min_gain=1.0)       # no sift removes every node
    assert mgr.bdd.configure()["reordering"] is False
    mgr.tick()
    assert mgr.bdd.configure()["reordering"] is False


def test_without_min_gain_the_warm_up_sifts_on_until_ended(monkeypatch):
    mgr = _started(monkeypatch, min_gain=0.0)
    assert mgr.bdd.configure()["reordering"] is True
    mgr.end_warmup()
    assert mgr.bdd.configure()["reordering"] is False
    mgr.tick()                                       # ended: a product starts nothing again
    assert mgr.bdd.configure()["reordering"] is False


def test_end_warmup_leaves_a_waiting_warm_up_waiting(monkeypatch):
    mgr = Manager("cudd", "warmup")
    mgr.declare(["a", "a'"])
    mgr.start_reordering({"a": "a'"})
    mgr.end_warmup()                                 # diagrams still small: the warm-up has not started
    monkeypatch.setattr(manager_mod, "WARMUP_NODES", 0)
    for _ in range(4):
        mgr.tick()
    assert mgr.bdd.configure()["reordering"] is True   # it starts once they are big


def test_the_fixpoint_ends_a_started_warm_up(monkeypatch):
    from adlne.limits import Deadline
    from benchmarks.gr1_families import grid_game
    from planners.backends.gr1.arena import Stats, build_game
    from planners.backends.gr1.game import solve_game
    monkeypatch.setattr(manager_mod, "WARMUP_NODES", 0)
    mgr = Manager("cudd", "warmup")
    game = build_game(grid_game(6), mgr)
    stats = Stats()
    fix = solve_game(game, stats, Deadline.never())
    assert fix.realizable and 4 <= stats.cpre < 200       # started, and fewer products than its 200
    assert mgr.bdd.configure()["reordering"] is False


def test_first_check_looks_after_the_first_product_then_on_the_usual_schedule(monkeypatch):
    mgr = Manager("cudd", "warmup")
    names = [n for k in range(4) for n in (f"x{k}", f"x{k}'")]
    mgr.declare(names)
    mgr.start_reordering({f"x{k}": f"x{k}'" for k in range(4)}, first_check=1)
    mgr.tick()                                       # small diagrams: looked at, nothing started
    assert mgr._pending and mgr._next_check == 4
    monkeypatch.setattr(manager_mod, "WARMUP_NODES", 0)
    mgr.tick()
    mgr.tick()
    assert mgr.bdd.configure()["reordering"] is False   # the next look is at the 4th product
    mgr.tick()
    assert mgr.bdd.configure()["reordering"] is True


def test_first_check_sifts_a_big_first_product(monkeypatch):
    monkeypatch.setattr(manager_mod, "WARMUP_NODES", 0)
    mgr = Manager("cudd", "warmup")
    mgr.declare(["a", "a'"])
    mgr.start_reordering({"a": "a'"}, first_check=1)
    mgr.tick()
    assert mgr.bdd.configure()["reordering"] is True


def test_last_check_keeps_the_static_order_when_the_diagrams_grow_late(monkeypatch):
    mgr = Manager("cudd", "warmup")
    mgr.declare(["a", "a'"])
    mgr.start_reordering({"a": "a'"}, first_check=1, last_check=8)
    for _ in range(8):                               # small diagrams up to the 8th product's look
        mgr.tick()
    monkeypatch.setattr(manager_mod, "WARMUP_NODES", 0)
    for _ in range(8):
        mgr.tick()
    assert mgr.bdd.configure()["reordering"] is False   # no warm-up starts after the last look


def test_last_check_lets_an_early_warm_up_start(monkeypatch):
    monkeypatch.setattr(manager_mod, "WARMUP_NODES", 0)
    mgr = Manager("cudd", "warmup")
    mgr.declare(["a", "a'"])
    mgr.start_reordering({"a": "a'"}, last_check=8)
    for _ in range(4):
        mgr.tick()
    assert mgr.bdd.configure()["reordering"] is True

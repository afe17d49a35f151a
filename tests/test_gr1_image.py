"""The partitioned image (planners/backends/gr1/image.py) against the monolithic relational product.

On random small relations (conjunctions of random functions over current and next bits) the
clustered image with early quantification must equal ``exists Q. R & T`` and its dual
``forall Q. ~R | T`` made in one product, for every cluster bound; a hand-checked schedule; and
the game solved with ENV_TRANS split (``build_game(partitioned="on")``) must give the same
winning region, iterates and strategy as the monolithic game.
"""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from adlne.limits import Deadline
from adlne.load import load_file
from adlne.translate_gr1 import to_gr1
from planners.backends.gr1.arena import Stats, build_game
from planners.backends.gr1.game import solve_game
from planners.backends.gr1.image import partition
from planners.backends.gr1.strategy import Strategy
from planners.bdd import Manager
from tests.helpers import EXAMPLES

CUR = ("a", "b", "c", "d")
NXT = ("a'", "b'", "c'", "d'")
BITS = CUR + NXT


def _manager() -> Manager:
    mgr = Manager()
    mgr.declare([v for pair in zip(CUR, NXT) for v in pair])
    return mgr


def _function(mgr: Manager, table: int, names: tuple[str, ...]) -> object:
    """The function of ``names`` whose truth table is the bits of ``table``."""
    u = mgr.false
    for row in range(1 << len(names)):
        if table >> row & 1:
            u |= mgr.cube({v: bool(row >> k & 1) for k, v in enumerate(names)})
    return u


@st.composite
def relations(draw):
    """Up to five conjuncts, each over two or three random bits, and a target over all bits."""
    conj = []
    for _ in range(draw(st.integers(1, 5))):
        names = tuple(draw(st.lists(st.sampled_from(BITS), min_size=1, max_size=3, unique=True)))
        conj.append((names, draw(st.integers(0, (1 << (1 << len(names))) - 1))))
    target = draw(st.integers(0, (1 << 16) - 1))
    target_bits = tuple(draw(st.lists(st.sampled_from(BITS), min_size=4, max_size=4, unique=True)))
    qvars = tuple(draw(st.lists(st.sampled_from(NXT), min_size=1, max_size=4, unique=True)))
    return conj, (target_bits, target), qvars, draw(st.sampled_from([0, 4, 10, 1000]))


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(relations())
def test_partitioned_image_is_the_monolithic_product(case):
    conj, (tbits, ttable), qvars, bound = case
    mgr = _manager()
    parts = [_function(mgr, table, names) for names, table in conj]
    target = _function(mgr, ttable, tbits)
    rel = mgr.true
    for u in parts:
        rel &= u
    p = partition(mgr, parts, qvars, bound)
    assert p.relation(mgr) == rel
    assert p.exists(mgr, target) == mgr.and_exists(rel, target, qvars)
    assert p.forall(mgr, target) == mgr.or_forall(~rel, target, qvars)
    quantified = [v for _, q in p.clusters for v in q] + list(p.first)
    assert sorted(quantified) == sorted(qvars)                  # every variable once


def test_schedule_quantifies_each_variable_after_its_last_cluster():
    """a' = a, b' = ~b, c' = a' & b: b' goes with its conjunct, c' next, a' (also read by c's) last."""
    mgr = _manager()
    a, b, ap, bp, cp = (mgr.var(v) for v in ("a", "b", "a'", "b'", "c'"))
    fa, fb, fc = ~mgr.xor(ap, a), ~mgr.xor(bp, ~b), ~mgr.xor(cp, ap & b)
    p = partition(mgr, [fa, fc, fb], ("a'", "b'", "c'", "d'"), bound=0)
    assert p.first == ("d'",)                                   # in no conjunct: quantified first
    assert [rel for rel, _ in p.clusters] == [fb, fc, fa]
    assert [q for _, q in p.clusters] == [("b'",), ("c'",), ("a'",)]
    assert p.exists(mgr, ap & cp) == a & b                      # a' and c' both true: a and b
    assert p.forall(mgr, ap | bp) == a | ~b
    one = partition(mgr, [fa, fc, fb], ("a'", "b'", "c'"), bound=1000)
    assert len(one.clusters) == 1 and one.clusters[0][0] == fa & fb & fc


def _same_game(spec):
    """The fixpoint and the strategy's moves with ENV_TRANS split into one cluster per conjunct and monolithic."""
    out = []
    for mode in ("on", "off"):
        game = build_game(spec, Manager(), partitioned=mode)
        assert (game.env_parts is None) == (mode == "off") or len(spec.env_trans) < 2
        stats = Stats()
        fix = solve_game(game, stats, Deadline.never())
        strategy = Strategy(spec, game, fix, stats)
        out.append((game, fix, strategy, stats.cpre))
    return out


@pytest.mark.parametrize("name,args", [("dynamic_navigation.adl", {}), ("vault.adl", {"N": 3}),
                                       ("switching/case1.adl", {}), ("tgrid.adl", {})])
def test_partitioned_game_solves_as_the_monolithic_one(name, args):
    spec = to_gr1(load_file(EXAMPLES / name, args))
    (g1, f1, s1, c1), (g2, f2, s2, c2) = _same_game(spec)
    assert f1.realizable == f2.realizable and c1 == c2
    assert g1.mgr.count(f1.winning & g1.dom, len(g1.enc.cur_bits)) == \
        g2.mgr.count(f2.winning & g2.dom, len(g2.enc.cur_bits))
    assert s1.size() == s2.size()


@pytest.mark.parametrize("name", ["dynamic_navigation.adl", "switching/case1.adl", "slippery.adl"])
def test_partitioned_predecessors_are_the_monolithic_ones(name):
    """``cpre``, ``cpre_mirrored`` and ``epre`` on one manager with and without the clusters."""
    from dataclasses import replace

    game = build_game(to_gr1(load_file(EXAMPLES / name)), Manager(), partitioned="on")
    assert game.env_parts is not None
    mono = replace(game, env_parts=None)
    stats = Stats()
    targets = [game.prime(g) for g in game.goals] + [game.prime(~a) for a in game.fairness] + [game.dom]
    for t in targets:
        assert game.cpre(t, stats) == mono.cpre(t, stats)
        assert game.epre(t, stats) == mono.epre(t, stats)
        flipped = game.prime(t)
        assert game.cpre_mirrored(flipped, game.mgr.true, stats) == mono.cpre_mirrored(flipped, game.mgr.true, stats)
        assert game.prime(game.cpre_mirrored(flipped, game.mgr.true, stats)) == game.cpre_within(t, game.mgr.true, stats)


def test_the_partition_is_a_backend_option():
    """``--opt partition=on``: the same answer and automaton as the default, the clusters reported."""
    import json

    from click.testing import CliRunner

    from planners.cli import main

    runs = {}
    for mode in ("off", "on"):
        r = CliRunner().invoke(main, ["solve", str(EXAMPLES / "dynamic_navigation.adl"), "--backend", "gr1",
                                      "--opt", f"partition={mode}", "--json"])
        runs[mode] = json.loads(r.stdout)
    off, on = runs["off"], runs["on"]
    assert off["status"] == on["status"] == "realizable" and off["plan"] == on["plan"]
    assert off["details"]["strategy_states"] == on["details"]["strategy_states"]
    assert "env_trans_clusters" not in off["details"] and on["details"]["env_trans_clusters"] >= 2
    bad = CliRunner().invoke(main, ["solve", str(EXAMPLES / "vault.adl"), "--backend", "gr1", "--opt", "partition=yes"])
    assert bad.exit_code == 33 and "option partition='yes' of backend 'gr1': expected one of off, auto, on" in bad.stderr

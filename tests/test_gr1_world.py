"""The world form of gr1 (planners/backends/gr1/world.py) against the explicit-state solver and the full form.

Random deterministic games whose system only picks outputs constrained by the next state must
get the explicit solver's realizability and winning region, and a strategy that keeps the
guarantees and stays winning from any winning state (the moves off the reached worlds are
chosen on demand); on the vault the world form gives the same plan, automaton and winning
region as the sets over (world, action), and its minimised machine wins by the reference
semantics. Games outside its shape say why it was not used.
"""

from __future__ import annotations

import random
from itertools import product

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from adlne.expr import And, Cmp, Const, Implies, Not, Or, Var, holds
from adlne.gr1spec import GR1Spec, GR1Variable, Part
from adlne.limits import Deadline
from adlne.load import load_file
from adlne.translate_gr1 import to_gr1
from planners.base import solve
from planners.backends.gr1 import GR1Backend, build_automaton
from planners.backends.gr1.backend import OPTIONS, synthesize_spec
from planners.backends.gr1.world import deterministic
from planners.bdd import Manager
from tests.explicit_gr1 import solve_gr1
from tests.helpers import EXAMPLES
from tests.mealy_check import choice_of, machine_wins

OPTS = {k: o.default for k, o in OPTIONS.items()}
DOMAINS = [(0, 1, True), (0, 2, False), (1, 3, False)]


@st.composite
def world_specs(draw):
    """Inputs moved by a function of the state (or stuck), outputs constrained by the next state."""
    n_in, n_out = draw(st.integers(1, 2)), draw(st.integers(1, 2))
    doms = [draw(st.sampled_from(DOMAINS)) for _ in range(n_in + n_out)]
    inputs = tuple(GR1Variable(f"x{k}", *doms[k]) for k in range(n_in))
    outputs = tuple(GR1Variable(f"y{k}", *doms[n_in + k]) for k in range(n_out))
    variables = inputs + outputs

    def atom(names, primed=False):
        v = draw(st.sampled_from([u for u in variables if u.name in names]))
        ref = Var(v.name, primed)
        if v.is_bool and draw(st.booleans()):
            return ref
        return Cmp(draw(st.sampled_from(["=", "!=", "<", ">="])), ref, Const(draw(st.integers(v.lo, v.hi))))

    def formula(names, primed=False, depth=2):
        if depth == 0 or draw(st.integers(0, 2)) == 0:
            return atom(names, primed)
        kind = draw(st.sampled_from(["and", "or", "not"]))
        if kind == "not":
            return Not(formula(names, primed, depth - 1))
        a, b = formula(names, primed, depth - 1), formula(names, primed, depth - 1)
        return And((a, b)) if kind == "and" else Or((a, b))

    every = [v.name for v in variables]
    ins = [v.name for v in inputs]
    env_trans = []
    for x in inputs:                  # x' = c when a condition holds, else x' = x: a function
        cond = formula(every)
        c = Const(draw(st.integers(x.lo, x.hi)))
        env_trans.append(Part(Implies(cond, Cmp("=", Var(x.name, True), c))))
        env_trans.append(Part(Implies(Not(cond), Cmp("=", Var(x.name, True), Var(x.name)))))
    if draw(st.booleans()):           # an assumption on the current state: the environment may be stuck
        env_trans.append(Part(formula(every)))
    sys_trans = [Part(Or((atom(ins, True), atom([y.name for y in outputs], True))))
                 for _ in range(draw(st.integers(0, 2)))]
    if draw(st.booleans()):           # a part on (x, y, x') only
        sys_trans.append(Part(Or((atom(every), atom(ins, True)))))
    return GR1Spec(inputs, outputs,
                   env_init=tuple(Part(formula(ins)) for _ in range(draw(st.integers(0, 1)))),
                   sys_init=tuple(Part(formula(every)) for _ in range(draw(st.integers(0, 1)))),
                   env_trans=tuple(env_trans), sys_trans=tuple(sys_trans),
                   env_liveness=tuple(Part(formula(ins)) for _ in range(draw(st.integers(0, 2)))),
                   sys_liveness=tuple(Part(formula(ins)) for _ in range(draw(st.integers(0, 2)))))


def random_worlds(spec, seed):
    """The game of ``spec``, its world form, every world, and a random set of them (``seed``)."""
    from planners.backends.gr1.arena import build_game
    from planners.backends.gr1.world import world_game

    rng = random.Random(seed)
    game = build_game(spec, Manager())
    wg, mgr = world_game(game), game.mgr
    worlds = list(mgr.pick_iter(wg.dom, game.enc.cur_inputs))
    some = mgr.false
    for w in worlds:
        if rng.random() < 0.5:
            some |= mgr.cube(w)
    return game, wg, worlds, some


def as_tuples(spec, states):
    names = [v.name for v in spec.variables]
    return {tuple(s[n] for n in names) for s in states}


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(world_specs())
def test_world_form_equals_the_explicit_solver(spec):
    expected = solve_gr1(spec)
    syn = synthesize_spec(spec, OPTS)
    assert syn.details["world_form"] == "used"
    assert syn.strategy.realizable == expected.realizable
    assert as_tuples(spec, syn.strategy.winning_valuations()) == set(expected.winning_region)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(world_specs(), st.integers(0, 2**32 - 1))
def test_world_strategy_keeps_guarantees_and_stays_winning_from_any_winning_state(spec, seed):
    strategy = synthesize_spec(spec, OPTS).strategy
    if not strategy.realizable:
        return
    rng = random.Random(seed)
    names = [v.name for v in spec.variables]
    in_names = [v.name for v in spec.inputs]
    winning = as_tuples(spec, strategy.winning_valuations())
    starts = sorted({t[:len(in_names)] for t in winning
                     if all(holds(p.formula, dict(zip(names, t))) for p in spec.sys_init)})
    if not starts:
        return
    in_vals = list(product(*(range(v.lo, v.hi + 1) for v in spec.inputs)))
    ctl = strategy.controller()
    x = dict(zip(in_names, rng.choice(starts)))     # not only initial states: off the reached worlds
    cur = dict(x, **ctl.step(x))
    assert all(holds(p.formula, cur) for p in spec.sys_init)
    for _ in range(10):
        assert tuple(cur[n] for n in names) in winning
        moves = [dict(zip(in_names, x2)) for x2 in in_vals
                 if all(holds(p.formula, cur, dict(zip(in_names, x2))) for p in spec.env_trans)]
        assert len(moves) <= 1                       # deterministic by construction
        if not moves:
            return
        nxt = dict(moves[0], **ctl.step(moves[0]))
        assert all(holds(p.formula, cur, nxt) for p in spec.sys_trans)
        cur = nxt


@pytest.mark.parametrize("n", [3, 5, 8])
def test_world_form_gives_the_vault_the_same_plan_automaton_and_region(n):
    model = load_file(EXAMPLES / "vault.adl", {"N": n})
    world = solve(GR1Backend(), model)
    full = solve(GR1Backend(), model, {"world": "false"})
    assert world.details["world_form"] == "used" and "world_form" not in full.details
    assert world.plan == full.plan and len(world.plan) == 3 + 2 * n
    for key in ("strategy_states", "winning_initial_states"):
        assert world.details[key] == full.details[key]
    if n == 3:
        spec = to_gr1(model)
        a = synthesize_spec(spec, OPTS).strategy
        b = synthesize_spec(spec, dict(OPTS, world=False)).strategy
        assert as_tuples(spec, a.winning_valuations()) == as_tuples(spec, b.winning_valuations())
        assert len(build_automaton(a).nodes) == len(build_automaton(b).nodes)


def test_world_form_minimised_vault_machine_wins_by_the_reference_semantics():
    model = load_file(EXAMPLES / "vault.adl", {"N": 6})
    strategy = GR1Backend().synthesize(model)
    assert strategy.fixpoint.moves is not None
    machine = strategy.minimal_machine(build_automaton(strategy))
    assert machine_wins(model, machine, choice_of(strategy)) is None


def test_world_form_solves_a_big_vault_with_a_shortest_plan():
    r = solve(GR1Backend(), load_file(EXAMPLES / "vault.adl", {"N": 40}))
    assert r.status.value == "realizable" and r.details["world_form"] == "used"
    assert len(r.plan) == 83 and r.details["strategy_states"] == 85


@pytest.mark.parametrize("example,reason", [
    ("switching/case1.adl", "not used: the environment's moves are not deterministic"),
    ("tgrid.adl", "not used: the environment's moves are not deterministic"),
])
def test_world_form_says_why_it_was_not_used(example, reason):
    r = solve(GR1Backend(), load_file(EXAMPLES / example))
    assert r.details["world_form"] == reason


def test_fair_outcomes_never_take_the_world_form():
    r = solve(GR1Backend(), load_file(EXAMPLES / "slippery.adl"))
    assert r.status.value == "realizable" and "world_form" not in r.details


def test_determinism_by_halves():
    mgr = Manager("cudd")
    mgr.declare(["a", "p", "q", "r"])
    a, p, q, r = (mgr.var(v) for v in "apqr")
    function = (p.equiv(a)) & (q.equiv(~a)) & r
    assert deterministic(mgr, function, ("p", "q", "r"), Deadline(None))
    assert not deterministic(mgr, function | (a & ~p & q & r), ("p", "q", "r"), Deadline(None))
    assert not deterministic(mgr, (p.equiv(a)) & (q | r), ("p", "q", "r"), Deadline(None))


def test_first_hit_from_the_last_world_s_guess_is_the_binary_search_s():
    from planners.backends.gr1.world import WorldStrategy
    ws = WorldStrategy.__new__(WorldStrategy)
    ws._last_hit = {}
    for lo, hi in ((0, 0), (0, 1), (0, 5), (2, 9)):
        for first in range(lo, hi + 1):               # the targets grow: hits from ``first`` on
            for last in (None, *range(lo - 1, hi + 3)):
                ws._last_hit = {} if last is None else {0: last}
                asked: list[int] = []
                hits = lambda k: asked.append(k) or k >= first    # noqa: E731
                assert ws._first_hit(0, lo, hi, hits) == min(first, hi)
                assert ws._last_hit[0] == min(first, hi)
                if last is not None and lo < last - 1 < hi and last - 1 == first:
                    assert len(asked) == 2               # the guess held: two tests, no search


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(world_specs())
def test_world_choice_by_scan_equals_the_choice_world_by_world(spec):
    strategy = synthesize_spec(spec, OPTS).strategy
    if not strategy.realizable:
        return
    ws = strategy.fixpoint.moves
    mgr, enc = strategy.game.mgr, strategy.game.enc
    worlds = ws.wg.prime(ws.winning_p)                # the winning worlds (the system to choose)
    for j in range(len(ws.paths)):
        try:
            ws.SMALL = 0                               # every set of worlds by the scan over the targets
            scanned = ws.choose(j, worlds)
            ws.SMALL = 10**9                           # every world on its own (binary search)
            one_by_one = ws.choose(j, worlds)
        finally:
            del ws.SMALL
        assert scanned == one_by_one
        assert mgr.exist(enc.cur_outputs, scanned) == worlds   # a move at every winning world


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(world_specs(), st.integers(0, 2**32 - 1))
def test_lift_at_one_world_is_the_lift_cut_there(spec, seed):
    """``lifter_at`` renames the cut relation instead of priming the sets; it must equal ``lift`` cut at ``x``."""
    game, wg, worlds, some = random_worlds(spec, seed)
    mgr, enc = game.mgr, game.enc
    for x in worlds:
        expected = mgr.cofactor(wg.lift(some), x)
        assert wg.lifter_at(x)(some) == expected
        assert wg.lift_at(some, x) == expected


def test_world_form_starts_where_only_the_environment_is_stuck():
    """Regression (found by hypothesis): no world wins, but a first action that leaves the
    environment without a move does; the world form's ranks must still offer it (``lift(false)``)."""
    x, y = GR1Variable("x0", 0, 1, True), GR1Variable("y0", 0, 2, False)
    spec = GR1Spec((x,), (y,), env_init=(), sys_init=(),
                   env_trans=(Part(Cmp("=", Var("x0", True), Var("x0"))), Part(Cmp("=", Var("y0"), Const(0)))),
                   sys_trans=(Part(Cmp("=", Var("y0", True), Const(0))),),
                   env_liveness=(), sys_liveness=(Part(Not(Cmp(">=", Var("x0"), Const(0)))),))
    world = synthesize_spec(spec, OPTS)
    full = synthesize_spec(spec, OPTS | {"world": False})
    assert world.details["world_form"] == "used" and world.strategy.realizable
    expected = {(a, b) for a in (0, 1) for b in (1, 2)}
    assert as_tuples(spec, world.strategy.winning_valuations()) == expected
    assert as_tuples(spec, full.strategy.winning_valuations()) == expected
    assert len(world.strategy.fixpoint.ranks[0]) == len(full.strategy.fixpoint.ranks[0]) == 1
    for x0 in (0, 1):
        assert world.strategy.controller().step({"x0": x0})["y0"] in (1, 2)

"""Property test: the BDD solver of ``gr1`` against the explicit-state solver of ``tests/explicit_gr1.py``.

On random small specifications the two must agree on realizability and on the winning region
(every full valuation), the environment's region must be its complement, and the strategy must
keep SYS_TRANS, stay in the winning region and never leave the declared domains.
"""

from __future__ import annotations

import random
from itertools import product

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from adlne.expr import And, Arith, Cmp, Const, Implies, Not, Or, Var, holds
from adlne.gr1spec import GR1Spec, GR1Variable, Part
from planners.backends.gr1 import GR1Backend
from planners.backends.gr1.backend import OPTIONS, synthesize_spec
from planners.backends.gr1.counter import env_fixpoint
from adlne.limits import Deadline
from planners.backends.gr1.arena import Stats
from tests.explicit_gr1 import solve_gr1

DOMAINS = [(0, 1, True), (0, 2, False), (1, 3, False), (0, 4, False)]


@st.composite
def specs(draw):
    n_in, n_out = draw(st.integers(1, 2)), draw(st.integers(1, 2))
    doms = [draw(st.sampled_from(DOMAINS)) for _ in range(n_in + n_out)]
    inputs = tuple(GR1Variable(f"x{k}", *doms[k]) for k in range(n_in))
    outputs = tuple(GR1Variable(f"y{k}", *doms[n_in + k]) for k in range(n_out))
    variables = inputs + outputs
    in_names = [v.name for v in inputs]
    all_names = [v.name for v in variables]

    def atom(cur: list[str], nxt: list[str]):
        refs = [Var(n) for n in cur] + [Var(n, True) for n in nxt]
        a = draw(st.sampled_from(refs))
        v = next(v for v in variables if v.name == a.name)
        if v.is_bool and draw(st.booleans()):
            return a
        op = draw(st.sampled_from(["=", "!=", "<", "<=", ">="]))
        if draw(st.booleans()):
            return Cmp(op, a, Const(draw(st.integers(v.lo - 1, v.hi + 1))))
        b = draw(st.sampled_from(refs))
        if draw(st.booleans()):
            return Cmp(op, a, Arith("+", b, Const(draw(st.integers(-1, 1)))))
        return Cmp(op, a, b)

    def formula(cur: list[str], nxt: list[str], depth: int = 2):
        if depth == 0 or draw(st.integers(0, 2)) == 0:
            return atom(cur, nxt)
        kind = draw(st.sampled_from(["and", "or", "not", "implies"]))
        if kind == "not":
            return Not(formula(cur, nxt, depth - 1))
        left, right = formula(cur, nxt, depth - 1), formula(cur, nxt, depth - 1)
        return {"and": And((left, right)), "or": Or((left, right)), "implies": Implies(left, right)}[kind]

    def parts(cur, nxt, lo, hi):
        return tuple(Part(formula(cur, nxt)) for _ in range(draw(st.integers(lo, hi))))

    return GR1Spec(inputs, outputs,
                   env_init=parts(in_names, [], 0, 1),
                   sys_init=parts(all_names, [], 0, 1),
                   env_trans=parts(all_names, in_names, 0, 2),
                   sys_trans=parts(all_names, all_names, 0, 2),
                   env_liveness=parts(all_names, all_names if draw(st.booleans()) else [], 0, 2),
                   sys_liveness=parts(all_names, all_names if draw(st.booleans()) else [], 0, 2))


def as_tuples(spec: GR1Spec, states: list[dict[str, int]]) -> set[tuple[int, ...]]:
    names = [v.name for v in spec.variables]
    return {tuple(s[n] for n in names) for s in states}


OPTS = {k: o.default for k, o in OPTIONS.items()}


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(specs())
def test_winning_region_and_realizability_equal_the_explicit_solver(spec):
    expected = solve_gr1(spec)
    syn = synthesize_spec(spec, OPTS)
    strategy = syn.strategy
    assert strategy.realizable == expected.realizable
    assert as_tuples(spec, strategy.winning_valuations()) == set(expected.winning_region)
    # the environment's fixpoint is the exact complement of the system's winning region
    g = strategy.game
    env = env_fixpoint(g, Stats(), Deadline(None))
    assert (env.region & g.dom) == (g.dom & ~strategy.winning)
    if not expected.realizable:
        assert syn.details["witness"]["kind"] in ("initial", "safety", "liveness")
        assert syn.details["witness"]["defeated"]


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(specs(), st.integers(0, 2**32 - 1))
def test_strategy_keeps_guarantees_and_stays_winning(spec, seed):
    strategy = synthesize_spec(spec, OPTS).strategy
    if not strategy.realizable:
        return
    rng = random.Random(seed)
    winning = as_tuples(spec, strategy.winning_valuations())
    names = [v.name for v in spec.variables]
    in_vals = list(product(*(range(v.lo, v.hi + 1) for v in spec.inputs)))
    env_init = [x for x in in_vals if all(holds(p.formula, dict(zip(names, x))) for p in spec.env_init)]
    if not env_init:
        return
    ctl = strategy.controller()
    x = dict(zip((v.name for v in spec.inputs), rng.choice(env_init)))
    y = ctl.step(x)
    cur = dict(x, **y)
    assert all(holds(p.formula, cur) for p in spec.sys_init)
    for _ in range(12):
        assert tuple(cur[n] for n in names) in winning
        for v in spec.variables:
            assert v.lo <= cur[v.name] <= v.hi
        moves = [dict(zip((v.name for v in spec.inputs), x2)) for x2 in in_vals
                 if all(holds(p.formula, cur, dict(zip((v.name for v in spec.inputs), x2)))
                        for p in spec.env_trans)]
        if not moves:
            return
        x2 = rng.choice(moves)
        y2 = ctl.step(x2)
        nxt = dict(x2, **y2)
        assert all(holds(p.formula, cur, nxt) for p in spec.sys_trans)
        cur = nxt


def test_backend_result_for_a_random_spec_is_never_empty():
    spec = GR1Spec((GR1Variable("x", 0, 2, False),), (GR1Variable("y", 0, 2, False),),
                   sys_trans=(Part(Cmp("=", Var("y", True), Var("x", True))),),
                   sys_liveness=(Part(Cmp("=", Var("y"), Const(5))),))   # no value reaches 5
    r = GR1Backend().solve_spec(spec)
    assert r.status.value == "unrealizable"
    assert r.details["witness"]["kind"] == "liveness"
    assert r.details["witness"]["defeated"] == ["Goal 1: y = 5"]
    assert r.details["winning_initial_states"] == 0

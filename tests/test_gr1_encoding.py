"""The gr1 backend's bit-blasting: every formula's BDD agrees with ``adlne.expr.holds`` on every valuation."""

from __future__ import annotations

from itertools import product

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from adlne.expr import And, Arith, Cmp, Const, Iff, Implies, Not, Or, Var, holds
from adlne.gr1spec import GR1Spec, GR1Variable
from adlne.errors import BackendError, UnsupportedError
from planners.backends.gr1.encoding import Encoding, bit_width
from planners.bdd.manager import Manager

# domains that are not powers of two, with offsets, and a Boolean
VARS = (GR1Variable("a", -2, 3, False), GR1Variable("b", 5, 7, False), GR1Variable("p", 0, 1, True))
NUMERIC = ("a", "b", "p")


def encoding() -> Encoding:
    spec = GR1Spec(inputs=VARS[:2], outputs=VARS[2:])
    return Encoding(spec, Manager("cudd"))


def valuations():
    doms = [range(v.lo, v.hi + 1) for v in VARS]
    for cur in product(*doms):
        for nxt in product(*doms):
            yield dict(zip((v.name for v in VARS), cur)), dict(zip((v.name for v in VARS), nxt))


def agrees(enc: Encoding, f) -> bool:
    u = enc.formula(f)
    for cur, nxt in valuations():
        bits = dict(enc.cube(cur), **enc.cube(nxt, primed=True))
        got = enc.mgr.cofactor(u, bits) == enc.mgr.true
        if got != holds(f, cur, nxt):
            return False
    return True


ints = st.recursive(
    st.one_of(st.integers(-9, 9).map(Const),
              st.builds(Var, st.sampled_from(NUMERIC), st.booleans())),
    lambda inner: st.one_of(
        st.builds(Arith, st.sampled_from(["+", "-"]), inner, inner),
        st.builds(lambda e, k: Arith("*", e, Const(k)), inner, st.integers(-3, 3)),
        st.builds(lambda e, k: Arith("*", Const(k), e), inner, st.integers(-3, 3))),
    max_leaves=4)
atoms = st.builds(Cmp, st.sampled_from(["=", "!=", "<", "<=", ">", ">="]), ints, ints)
formulas = st.recursive(
    st.one_of(atoms, st.builds(Var, st.just("p"), st.booleans())),
    lambda inner: st.one_of(
        st.builds(Not, inner),
        st.builds(lambda xs: And(tuple(xs)), st.lists(inner, max_size=3)),
        st.builds(lambda xs: Or(tuple(xs)), st.lists(inner, max_size=3)),
        st.builds(Implies, inner, inner), st.builds(Iff, inner, inner)),
    max_leaves=5)


@settings(max_examples=60, deadline=None)
@given(formulas)
def test_every_formula_matches_holds_on_every_valuation(f):
    assert agrees(encoding(), f)


def test_bit_widths():
    assert [bit_width(n) for n in (1, 2, 3, 4, 5, 8, 9, 12, 32)] == [0, 1, 2, 2, 3, 3, 4, 4, 5]


def test_domains_exclude_unused_codes():
    enc = encoding()
    a = enc.vars["a"]      # -2..3: 6 values in 3 bits, codes 6 and 7 are out of range
    assert a.width == 3 and not a.exact
    assert enc.mgr.count(enc.domain(a, False), 3) == 6
    assert enc.mgr.count(enc.domain(a, True), 3) == 6
    assert enc.domain(enc.vars["p"], False) == enc.mgr.true


def test_cube_and_decode_round_trip_with_offsets():
    enc = encoding()
    bits = enc.cube({"a": -2, "b": 7, "p": 1})
    assert enc.decode(bits, enc.inputs + enc.outputs) == {"a": -2, "b": 7, "p": 1}
    with pytest.raises(ValueError):
        enc.cube({"b": 8})


def test_interleaved_order_each_bit_next_to_its_primed_copy():
    enc = encoding()
    order = enc.order
    for k in range(0, len(order), 2):
        assert order[k + 1] == order[k] + "'"
    a_bits = [b for b in order if b.startswith("a@") and not b.endswith("'")]
    assert a_bits == ["a@2", "a@1", "a@0"]        # most significant first


def test_integer_used_as_formula_is_an_error():
    with pytest.raises(BackendError, match="integer variable a"):
        encoding().formula(Var("a"))


def test_product_of_two_variables_is_unsupported():
    with pytest.raises(UnsupportedError):
        encoding().formula(Cmp("=", Arith("*", Var("a"), Var("b")), Const(0)))


def test_deep_formula_needs_no_recursion():
    f = Var("p")
    for _ in range(5000):
        f = And((Var("p", True), f))
    enc = encoding()
    assert enc.formula(f) == enc.mgr.var("p@0") & enc.mgr.var("p@0'")


def test_loose_flags_go_right_below_the_hub_outputs():
    """Dynamic navigation's task flags meet the robot only through the action: they go right
    below it (before the position, which the other formulas link); the grid keeps its order."""
    from adlne.load import load_file
    from adlne.translate_gr1 import to_gr1
    from benchmarks.gr1_families import grid_game
    from planners.backends.gr1.order import variable_order
    from tests.helpers import EXAMPLES
    order = variable_order(to_gr1(load_file(EXAMPLES / "dynamic_navigation.adl")))
    assert order[:5] == ["act_SYS_1", "task1Done", "task2Done", "task3Done", "task4Done"]
    assert order.index("a_x") < order.index("o1_x") and order.index("step") > 4
    assert variable_order(grid_game(8))[:3] == ["ry", "rx", "oy"]     # no flag: FORCE's order

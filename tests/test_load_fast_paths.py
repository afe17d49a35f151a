"""The loader's fast paths give the IR (and the diagnostics) of the resolver as written.

The fast paths (``adlne.instances``: a quantifier's body compiled once; ``resolve._index_name``:
an element's name from its array's table; ``resolve._leaf_tests``: the last parameter expanded a
chunk at a time) are switched off for the reference load, so the reference is
``Resolver.formula`` resolving every instance; random small files with quantifiers, nested
quantifiers, primes, comparisons and out-of-range indices are loaded both ways.
"""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import adlne.resolve as resolve
from adlne.errors import LoadError
from adlne.load import load_text
from tests.helpers import EXAMPLES

HEADER = """const N = 3
const K = 2
var a[1..N]: bool
var b[1..2][1..N]: bool
var c: 0..3
var d: bool
input e[1..N]: bool
"""

# a literal over the quantifier's parameter Y (X: the action's parameter)
LITERALS = ["a[Y]", "!a[Y]", "b[1][Y]", "!b[K][Y]", "b[X][Y]", "a[K]", "d", "!d", "c = Y",
            "a[X]", "TRUE", "FALSE", "forall Z in 1..2: b[Z][Y]", "exists Z in 1..2, Z != Y: !b[Z][Y]"] * 3 + [
            "c' = Y", "a[Y]'", "!a[Y]'", "e[Y]", "N", "Y"]   # errors in some places: less often
RANGES = ["1..N", "1..N, Y != X", "{1, 3}", "1..N \\ {X}", "1..K, Y >= X", "2..2"] * 3 + ["0..N"]


@st.composite
def bodies(draw, depth: int = 0):
    """A quantifier body: a literal, or ``!``, ``&``, ``|``, ``(,)`` of bodies."""
    if depth >= 2 or draw(st.booleans()):
        return draw(st.sampled_from(LITERALS))
    left, right = draw(bodies(depth + 1)), draw(bodies(depth + 1))
    form = draw(st.sampled_from(["!({l})", "{l} & {r}", "{l} | {r}", "({l}, {r})"]))
    return form.format(l=left, r=right)


@st.composite
def quantified(draw):
    kind = draw(st.sampled_from(["forall", "exists"]))
    return f"{kind} Y in {draw(st.sampled_from(RANGES))}: {draw(bodies())}"


@st.composite
def files(draw):
    pre = ", ".join(draw(st.lists(quantified(), min_size=1, max_size=2)))
    eff = ", ".join(draw(st.lists(quantified(), min_size=1, max_size=2)))
    goal = draw(quantified()).replace("X", "1")
    tag = draw(st.sampled_from(["SYS", "ENV"]))
    return (HEADER + f"Action(act[X], {tag},\n  PRECOND: {{{pre}}}\n  EFFECT: {{{eff}}})\n"
            "  s.t. X in 1..N\n" + f"Goal({{{goal}}})\n")


def _load(text: str):
    """The model (or the diagnostics) and the warnings, as comparable values."""
    try:
        m = load_text(text, "gen.adl")
    except LoadError as e:
        return ("error", [d.format() for d in e.diagnostics])
    return ("model", m, [w.format() for w in m.warnings])


def _reference(text: str, monkeypatch: pytest.MonkeyPatch):
    """The load with every fast path off: each instance resolved as written."""
    with monkeypatch.context() as mp:
        mp.setattr(resolve, "compile_body", lambda *args: None)
        mp.setattr(resolve, "_index_name", lambda *args: None)
        mp.setattr(resolve, "_leaf_tests", lambda conds: None)
        return _load(text)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(files())
def test_fast_paths_give_the_reference_ir(monkeypatch, text):
    assert _load(text) == _reference(text, monkeypatch)


def test_generated_files_reach_both_answers_and_the_slow_instances(monkeypatch):
    """The generator makes loadable files and rejected ones, and an out-of-range instance (Y = 0)
    goes through ``Slow`` to the resolver's own error."""
    calls = []
    real = resolve.Resolver.formula

    def counting(self, e, ctx):
        calls.append(type(e).__name__)
        return real(self, e, ctx)

    text = HEADER + ("Action(act[X], SYS,\n  PRECOND: {forall Y in 0..N: !a[Y]}\n  EFFECT: {d})\n"
                     "  s.t. X in 1..N\nGoal({d})\n")
    got = _load(text)
    assert got[0] == "error" and "index 0 of a is out of range" in got[1][0]
    assert got == _reference(text, monkeypatch)
    ok = HEADER + (
        "Action(act[X], SYS,\n  PRECOND: {forall Y in 1..N, Y != X: !a[Y]}\n"
        "  EFFECT: {a[X], forall Y in 1..N, Y != X: !a[Y]})\n  s.t. X in 1..N\nGoal({d})\n")
    with monkeypatch.context() as mp:
        mp.setattr(resolve.Resolver, "formula", counting)
        fast = _load(ok)
    assert fast[0] == "model" and fast == _reference(ok, monkeypatch)
    assert "NotE" not in calls      # every instance of both bodies came from the compiled closures
    pre = fast[1].action["act[2]"].precondition[0].formula
    assert str(pre.args) == "(Not(arg=Var(name='a[1]', primed=False)), Not(arg=Var(name='a[3]', primed=False)))"


@pytest.mark.parametrize("path", sorted(EXAMPLES.glob("*.adl")), ids=lambda p: p.name)
def test_examples_load_as_the_reference(monkeypatch, path):
    for n in (None, 7):
        text = path.read_text()
        defines = {"N": n} if n is not None and "const N" in text else {}
        fast = load_text(text, str(path), defines)
        with monkeypatch.context() as mp:
            mp.setattr(resolve, "compile_body", lambda *args: None)
            mp.setattr(resolve, "_index_name", lambda *args: None)
            mp.setattr(resolve, "_leaf_tests", lambda conds: None)
            slow = load_text(text, str(path), defines)
        assert fast == slow and fast.warnings == slow.warnings

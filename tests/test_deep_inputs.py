"""Generated inputs far larger and deeper than the examples (issue 11): an answer or a located
error, never a traceback; ``s.t.`` grounding under the deadline."""

from __future__ import annotations

import json

import pytest
from click.testing import CliRunner

from adlne.errors import LoadError, TimeLimitExceeded
from adlne.expr import Or
from adlne.limits import Deadline
from adlne.load import load_text
from adlne.parse import MAX_DEPTH
from planners.cli import main
from tests.helpers import ExpiresAfter

HEAD = ("var x: bool\nvar y: bool\nvar n: 0..3\nInit({!x, !y, n = 0})\n"
        "Action(a, SYS, PRECOND: {!x} EFFECT: {x})\nAction(b, SYS, PRECOND: {x} EFFECT: {y})\n")


def with_goal(goal: str) -> str:
    return HEAD + f"Goal({{{goal}}})\n"


@pytest.mark.parametrize("terms", [20_000, pytest.param(100_000, marks=pytest.mark.slow)])
def test_a_long_disjunction_loads_flat(terms):
    model = load_text(with_goal(" | ".join(["y", "x & y"] * (terms // 2))))
    assert isinstance(model.goals[0].formula, Or) and len(model.goals[0].formula.args) == terms


@pytest.mark.parametrize("terms", [10_000, pytest.param(100_000, marks=pytest.mark.slow)])
def test_a_long_sum_loads_as_a_shallow_tree(terms):
    model = load_text(with_goal(" + ".join(["n"] * (terms // 2) + ["1"] * (terms // 2))
                                + f" >= {terms // 2} & y"))
    assert model.goals


@pytest.mark.parametrize("text", ["!" * 10_000 + "y", "(" * 10_000 + "y" + ")" * 10_000,
                                  "-" * 10_001 + "n = 0"])
def test_10000_deep_runs_of_one_operator_collapse(text):
    load_text(with_goal(text))


def test_real_nesting_past_the_limit_is_a_located_error():
    text = with_goal("(x | (y & " * 1000 + "y" + "))" * 1000)
    with pytest.raises(LoadError) as info:
        load_text(text, "deep.adl")
    (d,) = info.value.diagnostics
    assert d.message == f"expression nested more than {MAX_DEPTH} levels deep"
    assert d.pos.file == "deep.adl" and d.pos.line == 7 and d.pos.col > 1
    assert "at most 100 nested levels" in d.expected
    assert len(d.format().splitlines()[1]) < 120  # the long line is cut around the caret


def test_nesting_within_the_limit_is_read_and_solved():
    depth = MAX_DEPTH // 2 - 2
    text = with_goal("(x | (y & " * (depth // 2) + "y" + "))" * (depth // 2))
    assert load_text(text).goals


@pytest.mark.parametrize("backend", ["gr1", "sat", "goap"])
def test_every_backend_answers_on_wide_and_deep_files(backend, tmp_path):
    wide = tmp_path / "wide.adl"
    wide.write_text(with_goal(" | ".join(["y"] * 5_000)))
    deep = tmp_path / "deep.adl"
    deep.write_text(with_goal("(x | (y & " * 2000 + "y" + "))" * 2000))
    nested = tmp_path / "nested.adl"
    nested.write_text(with_goal("(x | (y & " * 20 + "y" + "))" * 20))
    r = CliRunner().invoke(main, ["solve", str(wide), str(deep), str(nested), "--backend", backend, "--json"])
    recs = [json.loads(line) for line in r.stdout.splitlines()]
    assert [rec["status"] for rec in recs] == [
        "realizable" if backend == "gr1" else "plan", "error", "realizable" if backend == "gr1" else "plan"]
    assert recs[1]["details"]["reason"] == f"expression nested more than {MAX_DEPTH} levels deep"
    assert "Traceback" not in r.stderr


def _st_file(n: int, terms: int) -> str:
    conds = " | ".join(f"(A = {i % (n + 1)} & B = {(7 * i + 1) % (n + 1)})" for i in range(terms))
    return (f"const N = {n}\nvar done: bool\nInit({{!done}})\n"
            f"Action(set[A][B], SYS, PRECOND: {{!done}} EFFECT: {{done}})\n"
            f"  s.t. A in 0..N, B in 0..N, {conds}\nGoal({{done}})\n")


def test_a_disjunctive_st_keeps_exactly_the_bindings_it_names():
    # 100 terms over A, B in 0..400: 160,801 pairs, 100 kept (this took minutes before issue 11)
    model = load_text(_st_file(400, 100))
    expected = sorted({(i % 401, (7 * i + 1) % 401) for i in range(100)})
    assert sorted(tuple(v for _, v in a.params) for a in model.actions) == expected


def test_st_expansion_is_under_the_deadline():
    with pytest.raises(TimeLimitExceeded, match="loading"):
        load_text(_st_file(3000, 3000), deadline=Deadline(0.2))


def test_the_compiled_conditions_agree_with_the_resolver():
    text = ("const N = 4\nvar done: bool\nInit({!done})\n"
            "Action(a[X][Y], SYS, PRECOND: {!done} EFFECT: {done})\n"
            "  s.t. X in 0..N, Y in 0..N, X != Y, (X + 2 * Y <= 6 | X = 4) -> Y > 0, !(Y = 3)\n"
            "Goal({done})\n")
    got = sorted(tuple(v for _, v in a.params) for a in load_text(text).actions)
    want = sorted((x, y) for x in range(5) for y in range(5)
                  if x != y and (not (x + 2 * y <= 6 or x == 4) or y > 0) and y != 3)
    assert got == want


def test_formula_walks_take_any_depth():
    """IR built in code (a PDDL reader, a translation) can be deeper than the parser allows."""
    from adlne.expr import Implies, Not, Var, holds, map_vars, prime, to_text

    deep = Var("x")
    for _ in range(20_000):
        deep = Not(deep)
    assert holds(deep, {"x": 1}) is True and to_text(deep) == "!" * 20_000 + "x"
    assert holds(prime(deep), {}, {"x": 0}) is False
    chain = Var("x")
    for _ in range(20_000):
        chain = Implies(Var("y"), chain)
    assert holds(chain, {"x": 0, "y": 0}) and not holds(chain, {"x": 0, "y": 1})
    assert to_text(map_vars(chain, lambda v: Var(v.name.upper()))).startswith("Y -> (Y -> (Y")


def test_the_parse_itself_checks_a_limited_deadline():
    """Regression: ``compare``/``check`` load in their own process, where lark's parse of a big
    file (2 s for 100,000 tokens) ran past ``--timeout`` (5.97 s wall for ``--timeout 3``)."""
    limit = ExpiresAfter(1)                      # its first check, before the parse, passes
    with pytest.raises(TimeLimitExceeded) as info:
        load_text(with_goal(" | ".join(["y"] * 20_000)), "wide.adl", deadline=limit)
    assert info.value.phase == "loading: parsing" and limit.checks == 2


def test_the_checked_parse_reads_what_the_plain_one_reads():
    text = with_goal("(x | (y & " * 10 + "y" + "))" * 10 + " | " + " | ".join(["x & y"] * 3_000))
    assert load_text(text, "a.adl", deadline=Deadline(600)) == load_text(text, "a.adl")
    broken = text.replace("Action(b", "Action(b b", 1)
    errors = []
    for limit in (None, Deadline(600)):
        with pytest.raises(LoadError) as info:
            load_text(broken, "a.adl", deadline=limit)
        errors.append(info.value.diagnostics)
    assert errors[0] == errors[1] and errors[0][0].pos.line == 6


def test_compare_stops_a_long_parse_at_its_timeout(tmp_path):
    """Every input gets its answer: the long one a timeout naming the parse, the next one its verdict."""
    big = tmp_path / "big.adl"
    big.write_text(with_goal(" | ".join(["y"] * 200_000)))
    small = tmp_path / "small.adl"
    small.write_text(with_goal("y"))
    r = CliRunner().invoke(main, ["compare", str(big), str(small), "--timeout", "0.2", "--json"])
    assert "time limit of 0.2 s reached while loading: parsing" in r.stderr
    recs = [json.loads(line) for line in r.stdout.splitlines()]
    assert recs[-1]["file"].endswith("small.adl")
    assert "Traceback" not in r.stderr

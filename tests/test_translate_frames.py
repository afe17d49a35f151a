"""The linear frames of ``adlne.translate_gr1`` (its module docstring) against spec section 6's table.

The table's form is ``tests/frames_reference.py``; the BDDs of ENV_TRANS (over the action
variables' domains), of every fair outcome and the realizability of the whole game are the
same on every example and on random models (nondeterministic outcomes, ENV tags, inputs,
idle actions, inertial variables, fair outcomes)."""

from __future__ import annotations

from dataclasses import replace

import pytest
from hypothesis import given, settings

from adlne.expr import TRUE, Cmp, Const, Formula, Implies, Not, Var, conj, disj
from adlne.gr1spec import Part
from adlne.load import load_file, load_text
from adlne.model import Action, Clause, Condition, Model, Outcome, Variable
from adlne.translate_gr1 import to_gr1
from planners.backends.gr1.encoding import Encoding, conjoin
from planners.backends.gr1.arena import Stats, build_game
from planners.backends.gr1.game import solve_game
from planners.bdd.manager import Manager
from adlne.limits import Deadline
from benchmarks.loading import counters, grid
from tests.equivalence.strategies import adl_problems, fair_games
from tests.frames_reference import table_fair_outcomes, table_sys_frames
from tests.helpers import EXAMPLES

SYS_FRAME_ORIGINS = ("laws 2 and 5:", "law 2: frame of ")


def _is_sys_frame(p: Part) -> bool:
    return p.origin.startswith(SYS_FRAME_ORIGINS)


def table_spec(model: Model):
    """``to_gr1`` with the table's per-action frames in place of the linear ones."""
    spec = to_gr1(model)
    env = [Part(f, "table") for f in table_sys_frames(model)] + [p for p in spec.env_trans if not _is_sys_frame(p)]
    fair = tuple(Part(f, p.origin) for f, p in zip(table_fair_outcomes(model), spec.fair_outcomes))
    return replace(spec, env_trans=tuple(env), fair_outcomes=fair)


def check_same_game(model: Model, solve: bool = True) -> None:
    """ENV_TRANS, the fair outcomes and SYS_TRANS: the same BDDs in the table's form and ours."""
    ours, table = to_gr1(model), table_spec(model)
    assert len(ours.fair_outcomes) == len(table.fair_outcomes)
    assert ours.sys_trans == table.sys_trans and ours.sys_init == table.sys_init
    mgr = Manager("cudd")
    enc = Encoding(ours, mgr)
    dom_y = enc.domains(enc.outputs, False)
    ours_sys = [enc.formula(p.formula) for p in ours.env_trans if _is_sys_frame(p)]
    table_sys = [enc.formula(f) for f in table_sys_frames(model)]
    assert conjoin(mgr, ours_sys) & dom_y == conjoin(mgr, table_sys) & dom_y
    rho = conjoin(mgr, [enc.formula(p.formula) for p in ours.env_trans]) & dom_y
    assert rho == conjoin(mgr, [enc.formula(p.formula) for p in table.env_trans]) & dom_y
    for a, b in zip(ours.fair_outcomes, table.fair_outcomes):
        assert enc.formula(a.formula) == enc.formula(b.formula), a.origin      # exactly, not modulo
    if solve:
        answers = []
        for spec in (ours, table):
            game = build_game(spec, Manager("cudd"))
            answers.append(solve_game(game, Stats(), Deadline.never(), stop_early=True).realizable)
        assert answers[0] == answers[1]


EXAMPLE_FILES = sorted(p.relative_to(EXAMPLES).as_posix() for p in EXAMPLES.rglob("*.adl"))


@pytest.mark.parametrize("name", EXAMPLE_FILES)
def test_every_example_has_the_tables_game(name: str) -> None:
    check_same_game(load_file(EXAMPLES / name))


def test_vault_20_has_the_tables_game() -> None:
    check_same_game(load_file(EXAMPLES / "vault.adl", {"N": 20}), solve=False)


def test_a_grid_has_the_tables_game_and_one_frame_part_per_cell() -> None:
    model = load_text(grid(3), "grid.adl")
    check_same_game(model)
    origins = [p.origin for p in to_gr1(model).env_trans]
    assert origins.count("law 2: frame of at[2][2]") == 1
    assert sum(o.startswith("law 2: frame of ") for o in origins) == 9    # blocked[*] is inertial
    assert sum(o.startswith("inertia: blocked") for o in origins) == 9


def test_counters_have_the_tables_game() -> None:
    check_same_game(load_text(counters(4), "counters.adl"))


@settings(max_examples=60, deadline=None, derandomize=True)
@given(problem=adl_problems("game"))
def test_random_games_have_the_tables_game(problem) -> None:
    check_same_game(load_text(problem.text, problem.file))


@settings(max_examples=40, deadline=None, derandomize=True)
@given(problem=fair_games())
def test_random_fair_games_have_the_tables_fair_outcomes(problem) -> None:
    check_same_game(load_text(problem.text, problem.file))


@settings(max_examples=30, deadline=None, derandomize=True)
@given(problem=adl_problems("classical"))
def test_random_classical_problems_have_the_tables_game(problem) -> None:
    check_same_game(load_text(problem.text, problem.file), solve=False)


# --- a tiny translation, checked by hand --------------------------------------------------------
def _unchanged(name: str) -> Formula:
    return Cmp("=", Var(name, True), Var(name))


def _tiny() -> Model:
    """``flip`` writes x in one outcome and k in the other; ``setY`` writes y; z is inertial."""
    x, y = Var("x"), Var("y")
    return Model(
        domain="tiny",
        variables=(Variable("x", 0, 1, True), Variable("y", 0, 1, True), Variable("k", 0, 3),
                   Variable("z", 0, 1, True)),
        actions=(Action("flip", "SYS", 1, (Clause(Not(x)),),
                        (Outcome(Var("x", True), frozenset({"x"})),
                         Outcome(Cmp("=", Var("k", True), Const(2)), frozenset({"k"})))),
                 Action("setY", "SYS", 2, (Clause(TRUE),), (Outcome(Var("y", True), frozenset({"y"})),)),
                 Action("both", "SYS", 3, (Clause(y),),
                        (Outcome(conj(Not(Var("x", True)), Not(Var("y", True))), frozenset({"x", "y"})),),
                        fair=True)),
        init=conj(Not(x), Not(y)),
        goals=(Condition(conj(x, y)),),
    )


def test_the_exact_parts_of_a_tiny_translation() -> None:
    spec = to_gr1(_tiny())
    act = Var("act_SYS")
    is_ = {n: Cmp("=", act, Const(n)) for n in range(4)}
    assert [(p.origin, p.formula) for p in spec.env_trans] == [
        ("laws 2 and 5: act_SYS = 1 -> EFF(flip) & FRAME(SYS)' on W(flip)",
         Implies(is_[1], disj(conj(Var("x", True), _unchanged("k")),
                              conj(Cmp("=", Var("k", True), Const(2)), _unchanged("x"))))),
        ("laws 2 and 5: act_SYS = 2 -> EFF(setY) & FRAME(SYS)' on W(setY)", Implies(is_[2], Var("y", True))),
        ("laws 2 and 5: act_SYS = 3 -> EFF(both) & FRAME(SYS)' on W(both)",
         Implies(is_[3], conj(Not(Var("x", True)), Not(Var("y", True))))),
        ("law 2: frame of x", disj(_unchanged("x"), is_[1], is_[3])),
        ("law 2: frame of y", disj(_unchanged("y"), is_[2], is_[3])),
        ("law 2: frame of k", disj(_unchanged("k"), is_[1])),
        ("inertia: z' = z", _unchanged("z")),
    ]
    frames = [p.formula for p in spec.env_trans[3:6]]
    assert [(p.origin, p.formula) for p in spec.fair_outcomes] == [
        ("fair outcome 1 of both", conj(is_[3], Not(Var("x", True)), Not(Var("y", True)), *frames))]
    check_same_game(_tiny())


def test_the_frames_grow_with_the_write_sets_not_actions_times_variables() -> None:
    """Vault at N: 3 + 2 N frame parts of one ``v' = v`` each; its actions have one outcome, no local frame."""
    for n in (5, 40):
        spec = to_gr1(load_file(EXAMPLES / "vault.adl", {"N": n}))
        frames = [p for p in spec.env_trans if p.origin.startswith("law 2: frame of ")]
        assert len(frames) == 3 + 2 * n
        moves = [p for p in spec.env_trans if p.origin.startswith("laws 2 and 5:")]
        assert not any(_has_unchanged(p.formula) for p in moves)
        # a frame part names the unchanged variable and each action writing it: moveTo[*] and
        # moveToDockingArea write every at_cabinet
        cab = next(p for p in frames if p.origin == "law 2: frame of at_cabinet[1]")
        assert len(cab.formula.args) == 1 + n + 1


def _has_unchanged(f: Formula) -> bool:
    stack = [f]
    while stack:
        node = stack.pop()
        if isinstance(node, Cmp):
            if isinstance(node.left, Var) and isinstance(node.right, Var) and node.left.primed:
                return True
            continue
        stack.extend(getattr(node, "args", ()))
        stack.extend(x for x in (getattr(node, "left", None), getattr(node, "right", None),
                                 getattr(node, "arg", None)) if x is not None)
    return False

"""The gr1 backend's FOND engine against an explicit solver written here, on random FOND PDDL tasks.

The reference below reads the PDDL text itself (propositional atoms, literal preconditions,
``oneof`` of literal conjunctions, delete before add) and computes, over all ``2^n`` states, the
strong fixpoint ``mu Y. Goal | StrongPre(Y)`` and Cimatti, Pistore, Roveri & Traverso's (2003)
strong-cyclic fixpoint ``nu Z. mu Y. Goal | (exists a: succ(a) <= Z and succ(a) & Y)``. The
engine must agree on solvability, and every policy it returns must pass the independent judge
(``planners.policy_check``). The larger tasks exercise the heuristic phase and the liveness
quotient, not only the blind one.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from adlne.fond import Effect, FondTask, Literals, Operator
from adlne.fond.model import fond_task
from adlne.limits import Deadline
from adlne.pddl import load_pddl
from planners.backends.gr1.fond.compiled import Compiled
from planners.backends.gr1.fond.explicit import ExplicitSearch, Solution
from planners.backends.gr1.fond.policy import full_policy_states, policy_states
from planners.backends.gr1.fond.solve import fond_route
from planners.base import Status, solve
from planners.policy_check import check_policy, read_policy_file
from planners.registry import get

Lits = tuple[tuple[int, bool], ...]


@st.composite
def literals(draw, n: int, min_size: int = 0, max_size: int = 3) -> Lits:
    atoms = draw(st.lists(st.integers(0, n - 1), min_size=min_size, max_size=max_size, unique=True))
    return tuple((a, draw(st.booleans())) for a in atoms)


@st.composite
def tasks(draw, max_atoms: int = 5):
    n = draw(st.integers(2, max_atoms))
    actions = []
    for _ in range(draw(st.integers(1, 6))):
        pre = draw(literals(n))
        outcomes = draw(st.lists(literals(n, 1, 3), min_size=1, max_size=3))
        actions.append((pre, outcomes))
    init = frozenset(draw(st.lists(st.integers(0, n - 1), unique=True)))
    goal = draw(literals(n, 1, 2))
    return n, actions, init, goal


def _lits_text(lits: Lits) -> str:
    return " ".join(f"(p{a})" if v else f"(not (p{a}))" for a, v in lits)


def pddl(task) -> tuple[str, str]:
    n, actions, init, goal = task
    acts = []
    for k, (pre, outcomes) in enumerate(actions):
        effects = [f"(and {_lits_text(o)})" for o in outcomes]
        effect = effects[0] if len(effects) == 1 else f"(oneof {' '.join(effects)})"
        acts.append(f"  (:action a{k} :parameters () :precondition (and {_lits_text(pre)}) :effect {effect})")
    domain = ("(define (domain rnd) (:requirements :strips :non-deterministic :negative-preconditions)\n"
              f"  (:predicates {' '.join(f'(p{i})' for i in range(n))})\n" + "\n".join(acts) + ")\n")
    problem = (f"(define (problem rnd-1) (:domain rnd) (:init {' '.join(f'(p{i})' for i in sorted(init))})\n"
               f"  (:goal (and {_lits_text(goal)})))\n")
    return domain, problem


# --- the reference: every state, the two fixpoints --------------------------------------------------
def _holds(lits: Lits, s: frozenset[int]) -> bool:
    return all((a in s) == v for a, v in lits)


def _apply(lits: Lits, s: frozenset[int]) -> frozenset[int]:
    add = {a for a, v in lits if v}
    delete = {a for a, v in lits if not v}
    return frozenset((s - delete) | add)


def reference(task, strong: bool) -> bool:
    n, actions, init, goal = task
    states = [frozenset(i for i in range(n) if m >> i & 1) for m in range(1 << n)]
    moves = {s: [frozenset(_apply(o, s) for o in outs) for pre, outs in actions
                 if _holds(pre, s) and all(_holds(o, o_s) for o in outs for o_s in [_apply(o, s)])]
             for s in states}
    goals = {s for s in states if _holds(goal, s)}

    def least(z: set) -> set:
        y = set(goals)
        while True:
            more = {s for s in z if s not in y and any(succ <= z and (succ <= y if strong else bool(succ & y))
                                                       for succ in moves[s])}
            if not more:
                return y
            y |= more

    z = set(states)
    while True:
        y = least(z)
        if strong or y == z:
            return init in y
        z = y


def _check_every_policy(task, strong: bool) -> None:
    domain, problem = pddl(task)
    with tempfile.TemporaryDirectory() as tmp:
        d, p, pol = Path(tmp) / "d.pddl", Path(tmp) / "p.pddl", Path(tmp) / "policy.json"
        d.write_text(domain)
        p.write_text(problem)
        model = load_pddl(d, p)
        solution = "strong" if strong else "strong-cyclic"
        r = solve(get("gr1"), model, {"solution": solution, "policy": str(pol)}, deadline=60)
        expected = reference(task, strong)
        assert r.status is (Status.REALIZABLE if expected else Status.UNREALIZABLE), (domain, problem, r.details)
        if r.status is Status.REALIZABLE and pol.exists():
            rules, kind = read_policy_file(str(pol), model)
            v = check_policy(model, rules, kind)
            assert v.valid, (domain, problem, v.reason)
        # the heuristic phase alone, on the same task, gives the same answer and a valid policy
        if fond_route(model):
            t = fond_task(model, adversarial=strong, fair_outcomes=not strong)
            search = ExplicitSearch(Compiled(t), Deadline(60), strong=strong, lazy=False)
            found = search.run()
            assert isinstance(found, Solution) == expected, (domain, problem)
            if isinstance(found, Solution):
                states = full_policy_states(search, found, Deadline(60))
                names = [v.name for v in model.variables]
                table = {tuple(1 if t.atoms.index(x) in _bits(s) else 0 for x in names): t.operators[o].name
                         for s, o in states}
                assert check_policy(model, table, solution).valid, (domain, problem)


def _bits(x: int) -> set[int]:
    return {i for i in range(x.bit_length()) if x >> i & 1}


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(tasks())
def test_strong_cyclic_agrees_with_the_reference(task):
    _check_every_policy(task, strong=False)


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(tasks())
def test_strong_agrees_with_the_reference(task):
    _check_every_policy(task, strong=True)


# --- dual FOND: fair and adversarial operators in one task, built as a FondTask --------------------
@st.composite
def dual_tasks(draw):
    n, actions, init, goal = draw(tasks(max_atoms=5))
    fair = [draw(st.booleans()) for _ in actions]
    return n, actions, init, goal, fair


def _fond(task) -> FondTask:
    n, actions, init, goal, fair = task

    def lits(x: Lits) -> Literals:
        return Literals(frozenset(a for a, v in x if v), frozenset(a for a, v in x if not v))

    ops = tuple(Operator(f"a{k}", (lits(pre),),
                         tuple(Effect(lits(o).pos, lits(o).neg) for o in outs), fair=fair[k] and len(outs) > 1)
                for k, (pre, outs) in enumerate(actions))
    return FondTask("dual", tuple(f"p{i}" for i in range(n)), ops, frozenset(init), (lits(goal),))


def dual_reference(task) -> bool:
    """``nu Z. mu Y. Goal | FairPre(Z, Y)``: a fair move all in Z, one in Y; an adversarial move all in Y."""
    n, actions, init, goal, fair = task
    states = [frozenset(i for i in range(n) if m >> i & 1) for m in range(1 << n)]
    moves = {s: [(fair[k] and len(outs) > 1, frozenset(_apply(o, s) for o in outs))
                 for k, (pre, outs) in enumerate(actions) if _holds(pre, s)] for s in states}
    goals = {s for s in states if _holds(goal, s)}
    z = set(states)
    while True:
        y = set(goals)
        while True:
            more = {s for s in z if s not in y and any(
                succ <= z and bool(succ & y) if is_fair else succ <= y for is_fair, succ in moves[s])}
            if not more:
                break
            y |= more
        if y == z:
            return init in y
        z = y


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(dual_tasks())
def test_dual_fond_agrees_with_the_reference(task):
    expected = dual_reference(task)
    compiled = Compiled(_fond(task))
    for liveness in ("on", "off"):
        found = ExplicitSearch(compiled, Deadline(30), liveness=liveness, lazy=False).run()
        assert isinstance(found, Solution) == expected, (task, liveness)
    blind = ExplicitSearch(compiled, Deadline(30), blind=True).explore(10_000, Deadline(30))
    assert isinstance(blind, Solution) == expected, task


def test_the_engine_giving_up_below_the_limit_is_unknown_not_unsupported(monkeypatch):
    """Regression (campaign, spiky-tireworld p06): past ``MAX_STATES`` the answer is ``unknown``."""
    import planners.backends.gr1.fond.solve as fond_solve

    monkeypatch.setattr(fond_solve, "BLIND_STATES", 1)       # skip the first, whole-graph phase
    monkeypatch.setattr(fond_solve, "HEURISTIC_SHARE", 0.0)  # the heuristic phase has no time
    monkeypatch.setattr(fond_solve, "MAX_STATES", 1)         # and the last phase gives up at once
    data = Path(__file__).parent / "fond_data"
    model = load_pddl(data / "spare-domain.pddl", data / "spare-p01.pddl")
    r = solve(get("gr1"), model, {}, deadline=60)
    assert r.status is Status.UNKNOWN
    assert "more than 1 states" in r.details["reason"]

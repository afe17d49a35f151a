"""FF's relaxed exploration and successor generation as numba kernels (``ff_kernel``) against
their Python formulation.

On every state of random small tasks (DNF preconditions and goals, several outcomes,
conditional effects, negative literals) and on states of suite instances reached by random
walks, the kernel must give the same heuristic, helpful operators and live atoms as
``Compiled.python_analyse``, with and without liveness, and the same applicable operators as
``Compiled.python_applicable``; the ``auto`` switch must move to the
kernel once its Python budget is spent and keep giving the same answers.
"""

from __future__ import annotations

import random
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from adlne.fond import Effect, FondTask, Literals, Operator
from adlne.fond.model import fond_task
from adlne.fond.task import CondEffect
from adlne.pddl import load_pddl
from planners.backends.gr1.fond import compiled as compiled_module
from planners.backends.gr1.fond.compiled import Compiled

SUITE = Path(__file__).resolve().parents[2] / "shared" / "benchmarks" / "external" / "fond-suite"


@st.composite
def literals(draw, n: int, max_size: int = 3) -> Literals:
    atoms = draw(st.lists(st.integers(0, n - 1), max_size=max_size, unique=True))
    signs = [draw(st.booleans()) for _ in atoms]
    return Literals(frozenset(a for a, v in zip(atoms, signs) if v),
                    frozenset(a for a, v in zip(atoms, signs) if not v))


@st.composite
def effects(draw, n: int) -> Effect:
    lits = draw(literals(n))
    conditional = tuple(CondEffect(draw(literals(n, 2)), *(lambda l: (l.pos, l.neg))(draw(literals(n, 2))))
                        for _ in range(draw(st.integers(0, 2))))
    return Effect(lits.pos, lits.neg, conditional)


@st.composite
def tasks(draw) -> FondTask:
    n = draw(st.integers(1, 7))
    ops = tuple(Operator(f"o{k}", tuple(draw(st.lists(literals(n), min_size=1, max_size=2))),
                         tuple(draw(st.lists(effects(n), min_size=1, max_size=3))), fair=True)
                for k in range(draw(st.integers(1, 7))))
    goal = tuple(draw(st.lists(literals(n), max_size=2)))
    return FondTask("random", tuple(f"p{i}" for i in range(n)), ops, frozenset(), goal)


def _same_everywhere(c: Compiled, states) -> int:
    kernel = Compiled(c.task, kernel="numba")
    checked = 0
    for s in states:
        for liveness in (True, False):
            want = c.python_analyse(s, liveness)
            got = kernel.analyse(s, liveness)
            assert (got.h, got.helpful, got.live) == (want.h, want.helpful, want.live), (bin(s), liveness)
            checked += 1
        assert kernel.applicable(s) == c.python_applicable(s), bin(s)
    return checked


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(tasks())
def test_kernel_matches_python_on_every_state(task: FondTask) -> None:
    c = Compiled(task, kernel="python")
    assert _same_everywhere(c, range(1 << c.n)) == 2 << c.n


def _walk(c: Compiled, steps: int, seed: int) -> list[int]:
    rng = random.Random(seed)
    s, out = c.init, []
    for _ in range(steps):
        out.append(s)
        ops = c.applicable(s)
        if not ops or c.is_goal(s):
            s = c.init
            continue
        s = rng.choice(c.outcomes[rng.choice(ops)]).apply(s)
    return out


@pytest.mark.skipif(not SUITE.is_dir(), reason=f"the FOND suite is not at {SUITE}")
@pytest.mark.parametrize("domain,problem", [("zenotravel", "p06"), ("first-responders-ipc08", "p44"),
                                            ("blocksworld-new", "p15"), ("triangle-tireworld", "p05"),
                                            ("faults-ipc08", "p20"), ("spiky-tireworld", "p03")])
def test_kernel_matches_python_on_suite_states(domain: str, problem: str) -> None:
    folder = SUITE / domain
    own = folder / f"d{problem[1:]}.pddl"          # faults pairs dNN.pddl with pNN.pddl
    model = load_pddl(own if own.is_file() else folder / "domain.pddl", folder / f"{problem}.pddl")
    c = Compiled(fond_task(model, fair_outcomes=True), kernel="python")
    states = _walk(c, 150, 7)
    assert _same_everywhere(c, states) == 2 * len(states)
    assert any(c.python_analyse(s).h > 0 for s in states)


def test_auto_switches_to_the_kernel_after_its_budget(monkeypatch) -> None:
    monkeypatch.setattr(compiled_module, "kernel_cached", lambda: True)
    monkeypatch.setattr(compiled_module, "COMPILE_AFTER", 1e-12)
    o = Operator("go", (Literals(),), (Effect(frozenset({1})), Effect(frozenset({0}))), fair=True)
    task = FondTask("t", ("a", "b"), (o,), frozenset(), (Literals(frozenset({1})),))
    c = Compiled(task)
    assert c.flat is None
    first = c.analyse(0)
    assert c.flat is not None, "auto binds the kernel once its Python budget is spent"
    again = c.analyse(0)
    # one operator makes the goal true; only the goal reads an atom (b)
    assert (first.h, first.helpful, first.live) == (again.h, again.helpful, again.live) == (1.0, frozenset({0}), 2)
    assert Compiled(task, kernel="python").flat is None
    with pytest.raises(ValueError, match="unknown kernel 'fast'"):
        Compiled(task, kernel="fast")


def test_auto_does_not_start_a_fresh_compilation_the_deadline_would_not_leave_time_for(monkeypatch) -> None:
    monkeypatch.setattr(compiled_module, "kernel_cached", lambda: False)
    o = Operator("go", (Literals(),), (Effect(frozenset({0})),))
    task = FondTask("t", ("a",), (o,), frozenset(), (Literals(frozenset({0})),))
    c = Compiled(task)
    c.budget = 0.0
    c.remaining = lambda: 1.0
    c.analyse(0)
    assert c.flat is None and c.budget == float("inf")


def test_warm_kernel_compiles_only_when_the_cache_lacks_it(monkeypatch) -> None:
    monkeypatch.setattr(compiled_module, "kernel_cached", lambda: True)
    assert compiled_module.warm_kernel() is False
    monkeypatch.setattr(compiled_module, "kernel_cached", lambda: False)
    assert compiled_module.warm_kernel() is True

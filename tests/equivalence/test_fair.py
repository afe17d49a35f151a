"""Games with fair outcomes (docs/fair.md): backends against ``tests.explicit_fair.solve_fair``.

The explicit solver plays the reference semantics position by position (no translation, no
BDDs). A backend that solves games must agree with it on realizability and, when it has the
strategy role, on the whole winning region, and its strategy must pass ``planners verify``
(which knows fair outcomes); one without fair outcomes must say ``unsupported``.
The explicit solver itself agrees with ``tests.explicit_gr1`` on games without fair actions.
"""

from __future__ import annotations

import pytest
from hypothesis import given

from adlne.load import load_text
from adlne.model import Model
from adlne.semantics import State
from adlne.translate_gr1 import to_gr1
from planners.base import Status
from planners.testing.families import Problem
from tests.explicit_fair import FairResult, solve_fair
from tests.explicit_gr1 import solve_gr1

from .checks import TIMEOUT, UNDECIDED, Verdict, _fail, plays_games, reference_winning_states, run_backend, strategy_of
from .profiles import profile_name, suite_settings
from .properties import load
from .strategies import adl_problems, fair_games

SLIP = """domain slip
var x: 0..3
Init({x = 0})
Action(step, SYS, PRECOND: {x < 3} EFFECT: %s {x = x + 1}, {x = x})
Goal({x = 3})
"""

DEAD_END = """domain dead
var x: 0..3
var broken: bool
Init({x = 0, !broken})
Action(go, SYS, PRECOND: {x < 2, !broken} EFFECT: fair {x = x + 1}, {broken})
Goal({x = 2})
"""

# dual FOND: the fair move may slip, the unfair shortcut may break; only the fair route wins
DUAL = """domain dual
var x: 0..3
var broken: bool
Init({x = 0, !broken})
Action(walk, SYS, PRECOND: {x < 3, !broken} EFFECT: fair {x = x + 1}, {x = x})
Action(jump, SYS, PRECOND: {x = 0, !broken} EFFECT: {x = 3}, {broken})
Goal({x = 3})
"""


def _problem(text: str, name: str) -> Problem:
    return Problem(name, 0, text, f"<{name}>", kind="game", label=name)


def check_fair_game(problem: Problem, backend, model: Model, reference: FairResult) -> Verdict:
    """Realizability and winning region as ``solve_fair`` finds them; ``unsupported`` is allowed."""
    name = backend.name
    result = run_backend(problem, model, backend, TIMEOUT)
    if result.status is Status.UNSUPPORTED:
        return Verdict(name, problem.name, False, result.details.get("reason", ""), unsupported=True)
    if result.status in UNDECIDED:
        raise _fail(problem, name, [f"undecided: {result.status.value}"])
    truth = "realizable" if reference.realizable else "unrealizable"
    if result.status.solved != reference.realizable:
        raise _fail(problem, name, [f"realizability: the backend says {result.status.value}, "
                                    f"the explicit fair solver says {truth}"])
    strategy = strategy_of(problem, backend, model, TIMEOUT)
    if strategy is None:
        return Verdict(name, problem.name, True)
    if reference.realizable:
        _check_strategy_wins(problem, name, model, strategy)
    ours = frozenset(State(s) for s in strategy.winning_states())
    if ours != reference.winning_states:
        lines = [f"winning region: the backend's has {len(ours)} states, the explicit fair "
                 f"solver's {len(reference.winning_states)}",
                 f"only the backend wins from: {sorted(map(dict, ours - reference.winning_states))[:3]}",
                 f"only the explicit solver wins from: {sorted(map(dict, reference.winning_states - ours))[:3]}"]
        raise _fail(problem, name, lines)
    return Verdict(name, problem.name, True)


def _check_strategy_wins(problem: Problem, name: str, model: Model, strategy) -> None:
    """``planners verify`` (which knows fair outcomes) accepts the strategy, stepped through the protocol."""
    from planners.runtime.verify import RuntimeExplorer, report_text, verify

    def answer(memory, state):
        move = strategy.step(dict(state), memory)
        return None if move is None else (move.actions, move.memory)

    report = verify(model, RuntimeExplorer(lambda s: answer(strategy.start(dict(s)), s), answer))
    if not report.ok:
        raise _fail(problem, name, [f"the strategy fails planners verify: {report_text(report)}"])


@pytest.fixture
def game_backend(backend):
    """The backend under test, when it solves games."""
    if not plays_games(backend):
        pytest.skip(f"{backend.name} plans classically; it does not solve games")
    return backend


@pytest.mark.parametrize("text, realizable", [
    (SLIP % "fair", True), (SLIP % "", False), (DEAD_END, False), (DUAL, True)],
    ids=["slip-fair", "slip-adversarial", "dead-end", "dual-fond"])
def test_the_explicit_fair_solver_on_small_cases(text, realizable):
    assert solve_fair(load_text(text)).realizable is realizable


@pytest.mark.parametrize("text", [SLIP % "fair", SLIP % "", DEAD_END, DUAL], ids=["slip-fair", "slip-adversarial",
                                                                                  "dead-end", "dual-fond"])
def test_small_fair_games(text, game_backend, record):
    model = load_text(text)
    verdict = record(check_fair_game(_problem(text, model.domain), game_backend, model, solve_fair(model)))
    if not verdict.checked:
        pytest.skip(f"{'unsupported: ' * verdict.unsupported}{verdict.reason}")


def test_random_fair_games(game_backend, record):
    @suite_settings(**({"max_examples": 100} if profile_name() == "ci" else {}))
    @given(problem=fair_games())
    def prop(problem: Problem) -> None:
        model = load(problem)
        record(check_fair_game(problem, game_backend, model, solve_fair(model)))

    prop()


@suite_settings()
@given(problem=adl_problems("game"))
def test_without_fair_actions_the_fair_solver_is_the_gr1_solver(problem):
    model = load(problem)
    spec = to_gr1(model)
    plain = solve_gr1(spec)
    fair = solve_fair(model)
    assert fair.realizable == plain.realizable, problem.source()
    ours = frozenset(tuple(s[v.name] for v in spec.inputs) for s in fair.winning_states)
    assert ours == reference_winning_states(spec, plain), problem.source()


@suite_settings()
@given(problem=fair_games())
def test_fairness_only_helps_the_system(problem):
    model = load(problem)
    unfair = load_text(problem.source().replace("EFFECT: fair ", "EFFECT: "))
    assert solve_fair(unfair).winning_states <= solve_fair(model).winning_states

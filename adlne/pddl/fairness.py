"""Fair outcomes for FOND PDDL: ``fairness=outcomes`` (exact) and ``fairness=window`` (the old encoding).

Strong-cyclic FOND solutions (Cimatti, Pistore, Roveri & Traverso 2003, "Weak, strong, and
strong cyclic planning via symbolic model checking") assume that an action retried forever in
a state eventually shows each of its outcomes: state-action strong fairness (Sardina &
D'Ippolito 2015).

``fairness=outcomes`` (``with_outcome_fairness``) marks every non-deterministic action fair
(``Action.fair``, docs/fair.md); the GR(1) backend decides that exactly with the fair
controllable predecessor of Banerjee, Majumdar, Mallik, Schmuck & Soudjani 2022
(``planners/backends/gr1/fair.py``): realizable means strong-cyclic solvable, unrealizable
means not. Backends without fair outcomes say ``unsupported``.

``fairness=window`` (``with_window_fairness``) is the earlier approximation, kept as a
documented alternative for backends and tools that know only GR(1) justice (a Slugs export,
for instance). It is a compassion condition ``[]<>took_a -> []<>(took_a & outcome_k)`` that GR(1)
cannot state, replaced by the justice that is sound for it:

- a record ``last_outcome`` in ``0..R`` that the environment sets with its choice: outcome ``k``
  of the non-deterministic action ``a`` also assigns ``last_outcome' = code(a, k)`` and
  ``outcome_age' = 0``; a deterministic action keeps the record and ages it while
  ``outcome_age < W`` (the window) and clears it to 0 when the age reaches ``W``;
- a toggle ``step_toggle`` that every action flips, and the ``Guarantee``
  ``step_toggle' != step_toggle | GOAL``: the system does not idle before the goal (idling there
  never helps it; forbidding it stops the system from freezing the record at a bad outcome and
  winning because an assumption then fails);
- one ``Fairness`` per non-deterministic action ``a`` and outcome ``k`` that writes something:
  ``[]<>!(last_outcome in codes(a) \\ {code(a, k)})``: infinitely often the record is not "a
  with another outcome than k".

Sound: a run that violates one of these takes ``a`` with other outcomes than ``k`` at least
once every ``W + 1`` steps from some point on (deterministic steps clear the record after
``W``, other non-deterministic steps overwrite it, idling is only allowed at the goal), so it
is unfair to outcome ``k``; with outcomes drawn at random such runs have probability 0, and the
record does not change the planning dynamics, so a winning GR(1) strategy gives a strong-cyclic
policy. Realizable therefore means strong-cyclic solvable. Not complete: a justice over states
cannot say "``a`` is taken infinitely often", so a policy that takes another non-deterministic
action, or more than ``W`` deterministic ones, between two tries of ``a`` is not covered (the
environment then meets the justice between the tries and never grants ``k``). Unrealizable with
this option means "no strong-cyclic policy that retries within the window", not "not
strong-cyclic solvable". Every action gets the record writes, so use the option with the GR(1)
backend only.
"""

from __future__ import annotations

from dataclasses import replace

from ..errors import UnsupportedError
from ..expr import Arith, Cmp, Const, Formula, Not, Var, conj, disj
from ..model import Action, Condition, Constraint, Model, Outcome, Variable
from .names import Namer

RECORD = "last_outcome"
AGE = "outcome_age"
TOGGLE = "step_toggle"
DEFAULT_WINDOW = 2


def with_fairness(model: Model, fairness: str, window: int = DEFAULT_WINDOW) -> Model:
    """The model under the PDDL option ``fairness`` (``none``, ``outcomes`` or ``window``)."""
    if fairness == "outcomes":
        return with_outcome_fairness(model)
    if fairness == "window":
        return with_window_fairness(model, window)
    return model


def with_outcome_fairness(model: Model) -> Model:
    """The model with every non-deterministic action's outcomes marked fair (exact strong-cyclic)."""
    if not any(len(a.outcomes) > 1 for a in model.actions):
        return model
    return replace(model, actions=tuple(replace(a, fair=True) if len(a.outcomes) > 1 else a
                                        for a in model.actions))


def with_window_fairness(model: Model, window: int = DEFAULT_WINDOW) -> Model:
    """The model with the outcome record, the no-idling guarantee and one Fairness per outcome."""
    if window < 0:
        raise ValueError("the fairness window is a non-negative number of steps")
    if model.env_tags or len(model.sys_tags) > 1:
        raise UnsupportedError("outcome fairness needs one SYS tag and no ENV tags")
    if len(model.goals) != 1:
        raise UnsupportedError(f"outcome fairness needs exactly one Goal, the model has {len(model.goals)}")
    nondet = [a for a in model.actions if len(a.outcomes) > 1]
    if not nondet:
        return model
    namer = Namer({v.name for v in model.variables})
    rec, age, tog = namer.unique(RECORD), namer.unique(AGE), namer.unique(TOGGLE)
    codes: dict[tuple[str, int], int] = {}
    for a in nondet:
        for k in range(len(a.outcomes)):
            codes[(a.name, k)] = len(codes) + 1
    flip = Cmp("!=", Var(tog, True), Var(tog))
    keep = disj(conj(Cmp("<", Var(age), Const(window)), Cmp("=", Var(rec, True), Var(rec)),
                     Cmp("=", Var(age, True), Arith("+", Var(age), Const(1)))),
                conj(Cmp(">=", Var(age), Const(window)), Cmp("=", Var(rec, True), Const(0)),
                     Cmp("=", Var(age, True), Const(window))))
    actions: list[Action] = []
    for a in model.actions:
        outs = []
        for k, o in enumerate(a.outcomes):
            if (a.name, k) in codes:
                record = conj(Cmp("=", Var(rec, True), Const(codes[(a.name, k)])),
                              Cmp("=", Var(age, True), Const(0)))
            else:
                record = keep
            outs.append(Outcome(conj(o.formula, record, flip), o.writes | {rec, age, tog}, o.pos))
        actions.append(replace(a, outcomes=tuple(outs)))
    fairness: list[Condition] = []
    for a in nondet:
        lo, hi = codes[(a.name, 0)], codes[(a.name, len(a.outcomes) - 1)]
        for k, o in enumerate(a.outcomes):
            if o.writes:   # granting an outcome that changes nothing never helps the system
                fairness.append(Condition(_not_other_outcome(rec, lo, hi, codes[(a.name, k)]), a.pos))
    goal = model.goals[0]
    no_idle = Constraint(disj(flip, goal.formula), "Guarantee", goal.pos)
    variables = model.variables + (Variable(rec, 0, len(codes)), Variable(age, 0, window),
                                   Variable(tog, 0, 1, is_bool=True))
    init = conj(model.init, Cmp("=", Var(rec), Const(0)), Cmp("=", Var(age), Const(window)), Not(Var(tog)))
    return replace(model, variables=variables, actions=tuple(actions), init=init,
                   fairness=model.fairness + tuple(fairness), guarantees=model.guarantees + (no_idle,))


def _not_other_outcome(rec: str, lo: int, hi: int, code: int) -> Formula:
    """``rec`` is not the code of another outcome of the same action (codes ``lo..hi``)."""
    return disj(Cmp("<", Var(rec), Const(lo)), Cmp(">", Var(rec), Const(hi)), Cmp("=", Var(rec), Const(code)))

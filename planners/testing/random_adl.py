"""Random ADLnE problems written as ``.adl`` text: one generator for benchmarks and for tests.

The generator draws through a ``Chooser`` (``integer(lo, hi)`` and ``choice(seq)``), so the
same code serves ``random.Random`` (the benchmark family "random problems by size") and a
``hypothesis`` draw (``tests/equivalence/strategies.py``, where the draws shrink). Three
profiles:

- ``deterministic``: Corollary 3.1.2 holds (thesis section 3.1; spec section 7): one ``SYS``
  tag, single-clause preconditions, one assignment outcome per action, a fully given ``Init``,
  no environment. ``Guarantee``s only speak of the next state and hold at ``Init``, so the
  game and the classical problem coincide (a next-state constraint that the initial state
  breaks would lose the game on the first idle step while the empty classical plan is fine).
- ``classical``: as ``deterministic`` plus DNF preconditions, several outcomes (the classical
  reading keeps the first) and open ``Init`` variables (the classical reading starts them at
  their smallest value).
- ``game``: small games for an explicit-state solver: ``SYS`` and ``ENV`` tags, inputs,
  several outcomes, ``Assume``, ``Fairness``, ``Guarantee`` over current and next state,
  one or two ``Goal``s and an open ``Init``.

``with_fair_outcomes`` turns a game into one with fair outcomes (docs/fair.md): some ``SYS``
actions get a second outcome that changes nothing (a slip) and some are marked ``fair``.
"""

from __future__ import annotations

import random
from dataclasses import dataclass, field, replace
from typing import Protocol, Sequence, TypeVar

T = TypeVar("T")
PROFILES = ("deterministic", "classical", "game")


class Chooser(Protocol):
    """The two draws the generator needs."""

    def integer(self, lo: int, hi: int) -> int:
        """An integer in ``lo..hi`` (both included)."""
        ...

    def choice(self, items: Sequence[T]) -> T:
        """One of ``items``."""
        ...


class RandomChooser:
    """A ``Chooser`` on a seeded ``random.Random``."""

    def __init__(self, seed: int):
        self._rng = random.Random(seed)

    def integer(self, lo: int, hi: int) -> int:
        """An integer in ``lo..hi``."""
        return self._rng.randint(lo, hi)

    def choice(self, items: Sequence[T]) -> T:
        """One of ``items``."""
        return self._rng.choice(list(items))


# ---------------------------------------------------------------------------------------------
# the problem as data, and its text


@dataclass(frozen=True)
class VarDecl:
    """A variable: Boolean or ``lo..hi``; ``owner`` is the tag that writes it, ``input`` or ``""``."""

    name: str
    lo: int = 0
    hi: int = 1
    is_bool: bool = True
    owner: str = ""
    bound: str = ""  # the name of the ``const`` that gives ``hi`` in the text, if any

    @property
    def is_input(self) -> bool:
        """True for an ``input``."""
        return self.owner == "input"


@dataclass(frozen=True)
class ActionDecl:
    """An action: precondition clauses and outcome clauses, each a tuple of conjunct texts."""

    name: str
    tag: str
    precondition: tuple[tuple[str, ...], ...]
    outcomes: tuple[tuple[str, ...], ...]
    cost: str = ""
    fair: bool = False  # ``EFFECT: fair ...``


@dataclass(frozen=True)
class ProblemSpec:
    """A whole problem before it is written as text."""

    domain: str
    variables: tuple[VarDecl, ...]
    init: tuple[str, ...]
    actions: tuple[ActionDecl, ...]
    goals: tuple[tuple[str, ...], ...]
    guarantees: tuple[tuple[str, ...], ...] = ()
    assumptions: tuple[tuple[str, ...], ...] = ()
    fairness: tuple[tuple[str, ...], ...] = ()
    consts: tuple[tuple[str, int], ...] = ()
    bool_array: str = ""  # Booleans declared as one array ``NAME[0..K]`` when set
    initial_values: tuple[tuple[str, int], ...] = field(default=(), compare=False)


def _clause(conjuncts: Sequence[str]) -> str:
    return "{" + ", ".join(conjuncts) + "}" if conjuncts else "TRUE"


def _clauses(clauses: Sequence[Sequence[str]]) -> str:
    if len(clauses) == 1 and not clauses[0]:
        return "TRUE"
    return ", ".join(_clause(c or ("TRUE",)) for c in clauses)


def adl_text(spec: ProblemSpec) -> str:
    """The ``.adl`` source of ``spec``."""
    lines = [f"domain {spec.domain}"]
    lines += [f"const {name} = {value}" for name, value in spec.consts]
    bools = [v for v in spec.variables if v.is_bool and not v.is_input]
    if spec.bool_array and bools:
        lines.append(f"var {spec.bool_array}[0..{len(bools) - 1}]: bool")
    for v in spec.variables:
        if spec.bool_array and v in bools:
            continue
        kind = "input" if v.is_input else "var"
        typ = "bool" if v.is_bool else f"{v.lo}..{v.bound or v.hi}"
        lines.append(f"{kind} {v.name}: {typ}")
    lines.append(f"Init({_clause(spec.init)})")
    for a in spec.actions:
        body = [f"Action({a.name}, {a.tag},", f"  PRECOND: {_clauses(a.precondition)}",
                f"  EFFECT: {'fair ' if a.fair else ''}{_clauses(a.outcomes)}"]
        if a.cost:
            body.append(f"  COST: {a.cost}")
        lines.append("\n".join(body) + ")")
    lines += [f"Guarantee({_clause(g)})" for g in spec.guarantees]
    lines += [f"Assume({_clause(g)})" for g in spec.assumptions]
    lines += [f"Fairness({_clause(g)})" for g in spec.fairness]
    lines += [f"Goal({_clause(g)})" for g in spec.goals]
    return "\n".join(lines) + "\n"


# ---------------------------------------------------------------------------------------------
# literals and effects


def _lit(c: Chooser, v: VarDecl, prime: str = "") -> str:
    """A satisfiable literal over ``v`` (``prime`` is ``'`` for the next state)."""
    n = v.name + prime
    if v.is_bool:
        return c.choice((n, "!" + n))
    op = c.choice(("=", "!=", "<=", ">=", "<", ">"))
    lo, hi = v.lo + (op == "<"), v.hi - (op == ">")
    return f"{n} {op} {c.integer(lo, hi)}"


def _value_of(text: str, v: VarDecl, value: int) -> bool:
    """The truth of a literal of ``_lit`` over ``v`` when ``v`` has ``value``."""
    body = text.replace("'", "")
    if v.is_bool:
        return (value == 1) != body.startswith("!")
    _, op, const = body.split(" ")
    k = int(const)
    return {"=": value == k, "!=": value != k, "<=": value <= k, ">=": value >= k,
            "<": value < k, ">": value > k}[op]


def _false_lit(c: Chooser, v: VarDecl, value: int, prime: str = "") -> str:
    """A literal over ``v`` that is false when ``v`` has ``value``."""
    n = v.name + prime
    if v.is_bool:
        return n if value == 0 else "!" + n
    other = c.choice([k for k in range(v.lo, v.hi + 1) if k != value])
    return c.choice((f"{n} = {other}", f"{n} != {value}"))


def _assignment(c: Chooser, v: VarDecl, ints: Sequence[VarDecl], profile: str,
                state: dict[str, int] | None = None) -> tuple[str, int | None]:
    """One conjunct of an outcome that writes ``v`` and, given ``state``, the value it gives ``v``.

    With a ``state`` the value stays inside ``v``'s domain (the form falls back to a constant).
    """
    if v.is_bool:
        value = c.integer(0, 1) if state is None or c.integer(0, 3) == 0 else 1 - state[v.name]
        return (v.name if value else "!" + v.name), value
    others = [w for w in ints if w.name != v.name and not w.is_input]
    forms = ["const", "inc", "dec", "const", "inc"]
    if others:
        forms += ["copy", "copy+1"]
    if v.lo >= 0:
        forms.append("double")
    if profile != "deterministic" and state is None:
        forms.append("atleast")
    form = c.choice(forms)
    cur = state[v.name] if state is not None else 0
    if form == "inc":
        k = c.integer(1, 2)
        text, value = f"{v.name} = {v.name} + {k}", cur + k
    elif form == "dec":
        text, value = f"{v.name} = {v.name} - 1", cur - 1
    elif form == "double":
        text, value = f"{v.name} = {v.name} * 2", cur * 2
    elif form == "atleast":  # not an assignment: the classical reading takes the smallest value
        return f"{v.name} >= {c.integer(v.lo, v.hi)}", None
    elif form in ("copy", "copy+1"):
        w = c.choice(others)
        extra = form == "copy+1"
        text = f"{v.name} = {w.name}" + (" + 1" if extra else "")
        value = (state[w.name] if state is not None else 0) + extra
    else:
        form = "const"
    if form == "const" or (state is not None and not v.lo <= value <= v.hi):
        value = c.integer(v.lo, v.hi)
        text = f"{v.name} = {value}"
    return text, value


def _exact_lit(v: VarDecl, value: int) -> str:
    """The literal ``v = value`` (``v`` or ``!v`` for a Boolean)."""
    if v.is_bool:
        return v.name if value else "!" + v.name
    return f"{v.name} = {value}"


def _true_lit(c: Chooser, v: VarDecl, value: int) -> str:
    """A literal over ``v`` that is true when ``v`` has ``value``."""
    if v.is_bool:
        return v.name if value else "!" + v.name
    options = [f"{v.name} = {value}"]
    options += [f"{v.name} != {k}" for k in range(v.lo, v.hi + 1) if k != value]
    options += [f"{v.name} <= {k}" for k in range(value, v.hi + 1)]
    options += [f"{v.name} >= {k}" for k in range(v.lo, value + 1)]
    return c.choice(options)


def _conjunction(c: Chooser, pool: Sequence[VarDecl], most: int, prime: str = "") -> tuple[str, ...]:
    """Literals over up to ``most`` distinct variables of ``pool`` (possibly none)."""
    k = c.integer(0, min(most, len(pool)))
    chosen = _distinct(c, pool, k)
    return tuple(_lit(c, v, prime) for v in chosen)


def _distinct(c: Chooser, pool: Sequence[VarDecl], k: int) -> list[VarDecl]:
    left = list(pool)
    out = []
    for _ in range(k):
        v = c.choice(left)
        left.remove(v)
        out.append(v)
    return out


def _outcome(c: Chooser, writable: Sequence[VarDecl], ints: Sequence[VarDecl], profile: str,
             state: dict[str, int] | None = None) -> tuple[tuple[str, ...], dict[str, int]]:
    """An outcome clause and, given ``state``, the values it writes."""
    k = c.integer(1, min(2, len(writable)))
    texts, values = [], {}
    for v in _distinct(c, writable, k):
        text, value = _assignment(c, v, ints, profile, state)
        texts.append(text)
        if value is not None:
            values[v.name] = value
    return tuple(texts), values


# ---------------------------------------------------------------------------------------------
# the generator


@dataclass(frozen=True)
class Limits:
    """How big a generated problem may be."""

    variables: int = 4
    actions: int = 5
    int_span: int = 3  # an integer variable has at most this many values minus one above lo
    costs: bool = True
    min_variables: int = 1
    min_actions: int = 1
    goal_literals: int = 2  # at most this many conjuncts in a planted goal (-1: every changed variable)


GAME_LIMITS = Limits(variables=3, actions=2, int_span=2, costs=False)


def generate(c: Chooser, profile: str = "deterministic", limits: Limits = Limits(),
             domain: str = "random") -> ProblemSpec:
    """A random problem of ``profile`` (see the module docstring)."""
    if profile not in PROFILES:
        raise ValueError(f"profile must be one of {', '.join(PROFILES)}, not {profile!r}")
    game = profile == "game"
    sys_tags = ("SYS",) if not game else c.choice((("SYS",), ("SYS_1", "SYS_2")))
    env_tags = () if not game else c.choice(((), ("ENV",), ("ENV_1", "ENV_2")))
    variables, consts, bool_array = _declare(c, limits, sys_tags, env_tags, game)
    state_vars = [v for v in variables if not v.is_input]
    values = {v.name: c.integer(v.lo, v.hi) for v in variables}
    if profile == "deterministic":
        given = list(state_vars)
    else:
        given = [v for v in state_vars if c.integer(0, 3) > 0]
    init = tuple(_init_lit(c, v, values[v.name], exact=not game) for v in given)
    if profile == "classical":  # the classical reading starts an open variable at its smallest value
        values.update({v.name: v.lo for v in state_vars if v not in given})

    path: list[dict[str, int]] = []
    if game:
        actions = _game_actions(c, variables, sys_tags + env_tags, limits)
        goals = [_conjunction(c, variables, 2) or (_lit(c, variables[0]),)]
        if c.integer(0, 2) == 0:
            goals.append((_lit(c, c.choice(variables)),))
    else:
        actions, path = _planted_actions(c, variables, values, profile, limits)
        goals = [_planted_goal(c, state_vars, path, limits.goal_literals)]
    guarantees = [_guarantee(c, state_vars, values, game, path) for _ in range(c.integer(0, 1))]
    assumptions, fairness = [], []
    env_side = [v for v in variables if v.owner.startswith("ENV") or v.is_input]
    if game and env_side:
        for _ in range(c.integer(0, 1)):
            lits = _conjunction(c, env_side, 2, "'")
            if lits:
                assumptions.append(("!(" + " & ".join(lits) + ")",))
        for _ in range(c.integer(0, 1)):
            fairness.append((_lit(c, c.choice(env_side)),))
    return ProblemSpec(domain, tuple(variables), init, tuple(actions), tuple(goals),
                       tuple(guarantees), tuple(assumptions), tuple(fairness), tuple(consts),
                       bool_array, tuple(sorted(values.items())))


def with_fair_outcomes(c: Chooser, spec: ProblemSpec) -> ProblemSpec:
    """``spec`` with some ``SYS`` actions given a slip outcome (``{TRUE}``) and some marked fair."""
    actions = []
    for a in spec.actions:
        if a.tag.startswith("SYS"):
            outcomes = a.outcomes
            if len(outcomes) == 1 and c.integer(0, 1):
                outcomes += ((),)
            a = replace(a, outcomes=outcomes, fair=len(outcomes) > 1 and c.integer(0, 3) > 0)
        actions.append(a)
    return replace(spec, actions=tuple(actions), domain=spec.domain + "_fair")


def _declare(c: Chooser, limits: Limits, sys_tags: tuple[str, ...], env_tags: tuple[str, ...],
             game: bool) -> tuple[list[VarDecl], list[tuple[str, int]], str]:
    """The variables (the first is written by the first ``SYS`` tag), the ``const``s, the array name."""
    array = c.choice(("", "", "f"))
    owners = list(sys_tags) + list(env_tags) + (["", "input"] if game else [sys_tags[0], ""])
    consts: list[tuple[str, int]] = []
    variables: list[VarDecl] = []
    nb = 0
    for i in range(c.integer(min(limits.min_variables, limits.variables), limits.variables)):
        owner = sys_tags[0] if i == 0 else c.choice(owners)
        if c.choice((True, False)):
            in_array = bool(array) and owner != "input"
            variables.append(VarDecl(f"{array}[{nb}]" if in_array else f"b{i}", owner=owner))
            nb += in_array
        else:
            lo = c.integer(0, 1)
            hi = lo + c.integer(1, limits.int_span)
            bound = ""
            if c.integer(0, 3) == 0:
                bound = f"H{i}"
                consts.append((bound, hi))
            variables.append(VarDecl(f"n{i}", lo, hi, False, owner, bound))
    return variables, consts, array if nb else ""


def _cost(c: Chooser, variables: Sequence[VarDecl], limits: Limits) -> str:
    if not limits.costs or c.integer(0, 2) < 2:  # shrinks to no COST
        return ""
    nonneg = [v for v in variables if not v.is_bool and v.lo >= 0 and not v.is_input]
    if nonneg and c.choice((True, False)):
        return f"{c.choice(nonneg).name} + 1"
    return str(c.integer(0, 3))


def _planted_actions(c: Chooser, variables: Sequence[VarDecl], values: dict[str, int], profile: str,
                     limits: Limits) -> tuple[list[ActionDecl], list[dict[str, int]]]:
    """The ``SYS`` actions; the first few, in order, form a plan from ``values`` (when no
    guarantee blocks it), each precondition true where the plan uses it. Returns the states the
    planted plan visits, the start first."""
    writable = [v for v in variables if v.owner]
    ints = [v for v in variables if not v.is_bool]
    state = dict(values)
    n = c.integer(min(limits.min_actions, limits.actions), limits.actions)
    planted = max(1, n - c.integer(0, 2))
    actions = []
    before: dict[str, int] = {}
    path = [dict(values)]
    for k in range(n):
        on_plan = k < planted
        multi = profile == "classical"
        at = state if on_plan else {v.name: c.integer(v.lo, v.hi) for v in variables}
        pre_vars = _distinct(c, variables, c.integer(0, min(2, len(variables))))
        # chain the plan: a planted step needs a value that the step before it made
        made = [v for v in variables if on_plan and v.name in before and before[v.name] != at[v.name]]
        if made and c.integer(0, 3) > 0:
            v = c.choice(made)
            pre_vars = [v] + [w for w in pre_vars if w.name != v.name][:1]
        first = tuple(_exact_lit(v, at[v.name]) if v in made else _true_lit(c, v, at[v.name])
                      for v in pre_vars)
        if not on_plan:  # a distractor does not apply at the start
            v = c.choice(variables)
            first = (_false_lit(c, v, values[v.name]),) + tuple(
                lit for w, lit in zip(pre_vars, first) if w.name != v.name)
        before = dict(at)
        clauses = [first]
        if multi and c.integer(0, 2) == 0:
            clauses.append(_conjunction(c, variables, 2) or (_lit(c, c.choice(variables)),))
        if clauses == [()] and n == 1:
            # the only action of a SYS tag, always enabled, would be a guarantee (law 3)
            v = c.choice(variables)
            clauses = [(_true_lit(c, v, at[v.name]),)]
        outcome, written = _outcome(c, writable, ints, profile, at)
        for _ in range(3 if on_plan else 0):  # a planted step changes something, mostly
            if any(at[name] != value for name, value in written.items()):
                break
            outcome, written = _outcome(c, writable, ints, profile, at)
        outcomes = [outcome]
        if multi and c.integer(0, 2) == 0:
            outcomes.append(_outcome(c, writable, ints, profile)[0])
        if on_plan:
            state.update(written)
            path.append(dict(state))
        actions.append(ActionDecl(f"a{k}", "SYS", tuple(clauses), tuple(outcomes),
                                  _cost(c, variables, limits)))
    return actions, path


def _planted_goal(c: Chooser, state_vars: Sequence[VarDecl], path: Sequence[dict[str, int]],
                  most: int = 2) -> tuple[str, ...]:
    """A goal that the initial values miss: the values of the last state of the planted plan
    that differs from the start, on what the plan's last steps changed."""
    values = path[0]
    final = next((s for s in reversed(path) if s != values), values)
    changed = [v for v in state_vars if final[v.name] != values[v.name]]
    if len(path) > 2 and c.integer(0, 3) > 0:
        prev = path[path.index(final) - 1] if final is not values else values
        recent = [v for v in changed if prev[v.name] != final[v.name]]
        changed = recent or changed
    if not changed:
        v = c.choice(state_vars)
        return (_false_lit(c, v, values[v.name]),)
    lits = []
    k = len(changed) if most < 0 else min(most, len(changed))
    for v in _distinct(c, changed, k if most < 0 else c.integer(1, k)):
        lits.append(_exact_lit(v, final[v.name]))
    return tuple(lits)


def _game_actions(c: Chooser, variables: Sequence[VarDecl], tags: Sequence[str],
                  limits: Limits) -> list[ActionDecl]:
    """Random actions of every tag that owns a variable: DNF preconditions, one or two outcomes."""
    ints = [v for v in variables if not v.is_bool]
    actions = []
    for tag in tags:
        writable = [v for v in variables if v.owner == tag]
        if not writable:
            continue
        for k in range(c.integer(1, limits.actions)):
            pre = tuple(_conjunction(c, variables, 2) for _ in range(c.integer(1, 2)))
            if len(pre) > 1 and not all(pre):
                pre = tuple(p for p in pre if p) or ((),)
            outcomes = tuple(_outcome(c, writable, ints, "game")[0] for _ in range(c.integer(1, 2)))
            prefix = "a" if tag.startswith("SYS") else "e"
            suffix = tag.split("_")[1] if "_" in tag else ""
            actions.append(ActionDecl(f"{prefix}{suffix}{k}", tag, pre, outcomes, _cost(c, variables, limits)))
    return actions


def _init_lit(c: Chooser, v: VarDecl, value: int, exact: bool) -> str:
    """An ``Init`` conjunct: ``v``'s value, or (in games) any literal that ``value`` satisfies."""
    if v.is_bool:
        return v.name if value else "!" + v.name
    if exact or c.integer(0, 1) == 0:
        return f"{v.name} = {value}"
    lit = _lit(c, v)
    return lit if _value_of(lit, v, value) else f"{v.name} = {value}"


def _guarantee(c: Chooser, state_vars: Sequence[VarDecl], values: dict[str, int], game: bool,
               path: Sequence[dict[str, int]] = ()) -> tuple[str, ...]:
    """A safety guarantee; outside games a next-state constraint that the initial values keep
    (and, mostly, every state of the planted plan)."""
    v = c.choice(state_vars)
    if game and c.integer(0, 1) == 0:
        w = c.choice(state_vars)
        if not v.is_bool and not w.is_bool and v.name != w.name:
            return (f"{v.name}' != {w.name}",)
    seen = {s[v.name] for s in path} | {values[v.name]}
    unseen = [k for k in range(v.lo, v.hi + 1) if k not in seen]
    if unseen and c.integer(0, 3) > 0:
        first = _exact_lit(v, c.choice(unseen)).replace(v.name, v.name + "'", 1)
    else:
        first = _false_lit(c, v, values[v.name], "'")
    others = [w for w in state_vars if w.name != v.name]
    if not others or c.integer(0, 2) == 0:
        return ("!(" + first + ")",) if not first.startswith("!") else (first[1:],)
    w = c.choice(others)
    return ("!(" + first + " & " + _lit(c, w, "'") + ")",)


def random_problem_text(seed: int, profile: str = "deterministic", limits: Limits = Limits()) -> str:
    """The ``.adl`` text of the seeded random problem ``seed``."""
    return adl_text(generate(RandomChooser(seed), profile, limits, domain=f"random{seed}"))

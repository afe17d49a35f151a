"""Why a deterministic problem has no plan: minimal sets of Goal conjuncts and the reason for each.

The classical reading (spec section 7) is grounded (``adlne.grounding.ground``). Two steps:

1. *Found* with relaxed reachability (``adlne.grounding.relaxed``: the planning graph without
   deletes, Blum and Furst 1997; Bonet and Geffner's h^max levels): a conjunct whose variables
   reach no satisfying combination of relaxed-reachable values is unreachable, and relaxed
   unreachability is a proof. Its reason is traced back through the achievers, as a landmark
   is (Hoffmann, Porteous and Sebastia, JAIR 2004): the actions that could make it true (all of
   them are a disjunctive action landmark of the goal), and for each the precondition literal
   that is itself never reached, down to a value that no action writes.
2. *Confirmed exactly*: breadth-first search over the grounded task's reachable states records
   which conjuncts hold together in some state. A set of conjuncts is a minimal conflict when no
   reachable state satisfies all of them and, for each one left out, some reachable state
   satisfies the others. Pairs are reported as "mutually exclusive in every reachable state"
   (with the static reason when every action making one true makes the other false). When the
   reachable states exceed the limit, only the relaxed proofs are reported, as such.
"""

from __future__ import annotations

import itertools
import time
from collections import deque
from dataclasses import replace
from typing import Any, Mapping, Sequence

from adlne.conditions import source_line
from adlne.errors import UnsupportedError
from adlne.expr import And, Formula, current_names, holds, to_text
from adlne.grounding import GroundTask, applicable, apply, atoms_to_state, ground, relaxed_levels
from adlne.grounding.ground import sys_actions
from adlne.grounding.initial import classical_initial
from adlne.limits import Deadline
from adlne.model import Action, Model
from planners.base import Explanation, Obligation, Status

MAX_STATES = 500_000
MAX_CORES = 20
_COMBINATIONS = 20_000


def goal_conjuncts(formula: Formula) -> tuple[Formula, ...]:
    """The top-level conjuncts of a Goal (nested ``&`` flattened)."""
    if isinstance(formula, And):
        return tuple(c for a in formula.args for c in goal_conjuncts(a))
    return (formula,)


class _Relaxed:
    """Relaxed-reachable values of every variable (h^max levels of the grounded task)."""

    def __init__(self, model: Model, task: GroundTask):
        self.model = model
        lv = relaxed_levels(task)
        values: dict[str, set[int]] = {v.name: set() for v in model.variables}
        for i, (name, value) in enumerate(task.meaning):
            if name not in values:
                continue
            if model.var[name].is_bool:
                if lv.pos[i] is not None:
                    values[name].add(1)
                if lv.neg[i] is not None:
                    values[name].add(0)
            elif lv.pos[i] is not None:
                values[name].add(value)
        self.values = {k: frozenset(v) for k, v in values.items()}

    def satisfiable(self, f: Formula) -> bool:
        """Some combination of relaxed-reachable values satisfies ``f`` (over the current state)."""
        names = sorted(current_names(f))
        pools = [sorted(self.values[n]) for n in names]
        for k, combo in enumerate(itertools.product(*pools)):
            if k >= _COMBINATIONS:
                return True           # too many to enumerate: not a proof, so say "reachable"
            if holds(f, dict(zip(names, combo))):
                return True
        return False


def explain_no_plan(model: Model, deadline: Deadline | None = None, max_states: int = MAX_STATES,
                    max_cores: int = MAX_CORES) -> Explanation:
    """The no-plan explanation of ``model``'s classical reading (``plan`` when a plan exists)."""
    deadline = deadline or Deadline.never()
    start = time.perf_counter()
    if len(model.goals) != 1:
        raise UnsupportedError(f"{len(model.goals)} Goals; the classical reading plans to one Goal")
    task = ground(model)
    deadline.check("grounding")
    goal = model.goals[0]
    parts = goal_conjuncts(goal.formula)
    relaxed = _Relaxed(model, task)
    unreachable = [k for k, c in enumerate(parts) if not relaxed.satisfiable(c)]
    masks, states, complete, plan_length = _explore(model, task, parts, deadline, max_states)
    obligations = [Obligation("Goal conjunct", to_text(c), goal.pos.file, goal.pos.line, goal.pos.col,
                              source=source_line(goal.pos).strip()) for c in parts]
    details: dict[str, Any] = {"conjuncts": len(parts), "reachable_states": states, "exhaustive": complete,
                               "relaxed_unreachable": [to_text(parts[k]) for k in unreachable]}
    if task.notes:
        details["classical_reading"] = list(task.notes)
    if plan_length is not None:
        details["plan_length"] = plan_length
        return Explanation(Status.PLAN, model.file, seconds=time.perf_counter() - start, details=details,
                           story=(f"a plan of {plan_length} step(s) reaches the Goal at line {goal.pos.line} "
                                  "(breadth-first search of the classical reading)",))
    if complete:
        cores = _minimal_conflicts(masks, len(parts), max_cores)
        minimal = True
    elif unreachable:
        cores = [(k,) for k in unreachable]
        minimal = True
    else:
        details["reason"] = (f"the reachable states exceed {max_states} and relaxed reachability reaches "
                             "every Goal conjunct: no proof either way")
        return Explanation(Status.UNKNOWN, model.file, seconds=time.perf_counter() - start, details=details)
    story = _reasons(model, task, relaxed, parts, cores, unreachable, states, complete)
    return Explanation(Status.NO_PLAN, model.file, tuple(tuple(obligations[k] for k in c) for c in cores),
                       minimal, complete, states, time.perf_counter() - start, tuple(story), (), details)


def _explore(model: Model, task: GroundTask, parts: Sequence[Formula], deadline: Deadline,
             max_states: int) -> tuple[set[int], int, bool, int | None]:
    """Breadth-first search of the grounded task: the masks of conjuncts that hold together somewhere."""
    every = (1 << len(parts)) - 1

    def mask(atoms: frozenset[int]) -> int:
        state = atoms_to_state(task, atoms)
        m = 0
        for k, c in enumerate(parts):
            if holds(c, state):
                m |= 1 << k
        return m

    start = task.initial
    depth = {start: 0}
    queue = deque([start])
    masks: set[int] = set()
    while queue:
        s = queue.popleft()
        m = mask(s)
        if m == every:
            return masks | {m}, len(depth), False, depth[s]
        masks.add(m)
        deadline.check("exploring the reachable states")   # each expansion: one may add hundreds of states
        for op in task.operators:
            if applicable(op, s):
                s2 = apply(op, s)
                if s2 not in depth:
                    if len(depth) >= max_states:
                        return masks, len(depth), False, None
                    depth[s2] = depth[s] + 1
                    queue.append(s2)
    return masks, len(depth), True, None


def _minimal_conflicts(masks: set[int], n: int, limit: int) -> list[tuple[int, ...]]:
    """Every minimal set of conjuncts that no reachable state satisfies together (smallest first)."""
    def reachable(subset: int) -> bool:
        return any(subset & m == subset for m in masks)

    found: list[int] = []
    for size in range(1, n + 1):
        for combo in itertools.combinations(range(n), size):
            s = sum(1 << k for k in combo)
            if reachable(s) or any(f & s == f for f in found):
                continue
            found.append(s)
            if len(found) >= limit:
                return [tuple(k for k in range(n) if f >> k & 1) for f in found]
        if size >= 3 and found:
            break                    # larger conflicts only when no small one explains it
    return [tuple(k for k in range(n) if f >> k & 1) for f in found]


# ---------------------------------------------------------------------------------------------
# reasons


def _reasons(model: Model, task: GroundTask, relaxed: _Relaxed, parts: Sequence[Formula],
             cores: Sequence[tuple[int, ...]], unreachable: Sequence[int], states: int,
             complete: bool) -> list[str]:
    goal = model.goals[0]
    lines = [f"No plan reaches the Goal at line {goal.pos.line}"
             + (f" ({_count(states, 'reachable state')}, all explored)." if complete else
                f" (relaxed reachability proves it; the {states} states explored are not all).")]
    s0, _ = classical_initial(model)
    told: set[str] = set()
    for core in cores:
        texts = [to_text(parts[k]) for k in core]
        if len(core) == 1:
            k = core[0]
            if k in unreachable:
                lines.append(f"- {texts[0]} is never reached:")
                lines += ["    " + x for x in _why_not(model, task, relaxed, parts[k], s0, set(), told)]
            else:
                lines.append(f"- {texts[0]} holds in none of the reachable states (the relaxation, "
                             "which ignores what actions undo, misses why)")
        elif len(core) == 2:
            why = _static_mutex(model, parts[core[0]], parts[core[1]])
            lines.append(f"- {texts[0]} and {texts[1]} are mutually exclusive in every reachable state"
                         + (f": {why}" if why else f" (checked in all {_count(states, 'reachable state')})"))
        else:
            lines.append("- " + ", ".join(texts[:-1]) + f" and {texts[-1]} never hold together in a "
                         "reachable state (each smaller part of them does)")
    return lines


def _why_not(model: Model, task: GroundTask, relaxed: _Relaxed, f: Formula, s0: Mapping[str, int],
             seen: set[str], told: set[str], depth: int = 0) -> list[str]:
    """Why the relaxation never reaches ``f``: back through its achievers (a landmark chain).

    ``told`` collects the conditions already explained (later mentions say "see above").
    """
    names = sorted(current_names(f))
    text = to_text(f)
    told.add(text)
    if len(names) != 1:
        shown = ", ".join(f"{n} in {_values(relaxed.values[n])}" for n in names)
        return [f"no reachable combination of values satisfies it ({shown})"]
    (name,) = names
    start = _value_text(model, name, s0[name])
    wanted = frozenset(k for k in model.var[name].domain if holds(f, {name: k}))
    writers = [a for a in sys_actions(model) if name in a.outcomes[0].writes]
    if not writers:
        return [f"no action writes {name}, and {start} from the start"] + _pddl_hint(model, name)
    achievers = [a for a in writers if _can_set(a, name, wanted)]
    if not achievers:
        return [f"no action makes {text} true, and {start} from the start"]
    if name in seen or depth >= 6:
        return [f"(and so on: {name} again)"]
    seen = seen | {name}
    out: list[str] = []
    for a in achievers[:4]:
        blocker = _blocker(relaxed, a)
        if blocker is None:
            out.append(_no_operator(model, task, a, text))
            continue
        need = to_text(blocker)
        if need in told:
            out.append(f"{a.name} (line {a.pos.line}) would make {text} true, but it needs {need}, "
                       "which is never reached (see above)")
            continue
        out.append(f"{a.name} (line {a.pos.line}) would make {text} true, but it needs {need}, "
                   "which is never reached:")
        out += ["  " + x for x in _why_not(model, task, relaxed, blocker, s0, seen, told, depth + 1)]
    if len(achievers) > 4:
        out.append(f"(and {len(achievers) - 4} more actions, none of them ever applicable)")
    return out


def _can_set(a: Action, name: str, wanted: frozenset[int]) -> bool:
    """The first outcome of ``a`` may give ``name`` a value in ``wanted``."""
    from adlne.grounding.ground import assignment
    from adlne.expr import conjuncts
    from adlne.expr import Const

    for c in conjuncts(a.outcomes[0].formula):
        found = assignment(c, a.outcomes[0].writes)
        if found is not None and found[0] == name:
            return not isinstance(found[1], Const) or found[1].value in wanted
    return True


def _blocker(relaxed: _Relaxed, a: Action) -> Formula | None:
    """A precondition conjunct of ``a`` that the relaxation never reaches, one per clause (None: none)."""
    found = None
    for clause in a.precondition:
        hit = next((c for c in goal_conjuncts(clause.formula) if not relaxed.satisfiable(c)), None)
        if hit is None:
            return None
        found = found or hit
    guard = None if relaxed.satisfiable(a.domain_guard) else a.domain_guard
    return found or guard


def _no_operator(model: Model, task: GroundTask, a: Action, text: str) -> str:
    """Why ``a`` never makes ``text`` true though its precondition can hold."""
    if any(op.action == a.name for op in task.operators):
        return f"{a.name} (line {a.pos.line}) applies, but never makes {text} true from a reachable state"
    for g in model.guarantees:
        try:
            alone = ground(replace(model, guarantees=tuple(x for x in model.guarantees if x is not g)))
        except UnsupportedError:
            continue
        if any(op.action == a.name for op in alone.operators):
            return (f"{a.name} (line {a.pos.line}) would make {text} true, but every step of it breaks "
                    f"the Guarantee at line {g.pos.line} ({to_text(g.formula)})")
    return f"{a.name} (line {a.pos.line}) would make {text} true, but it is never applicable"


def _value_text(model: Model, name: str, value: int) -> str:
    """``battery_low is true`` / ``x is 3``."""
    if model.var[name].is_bool:
        return f"{name} is {'true' if value else 'false'}"
    return f"{name} is {value}"


def _static_mutex(model: Model, f: Formula, g: Formula) -> str:
    """``every action that makes A true makes B false, and the other way round`` when that holds."""
    def single(x: Formula) -> str | None:
        names = current_names(x)
        return next(iter(names)) if len(names) == 1 else None

    p, q = single(f), single(g)
    if p is None or q is None or p == q:
        return ""
    acts = sys_actions(model)

    def breaks(a: Action, makes: tuple[str, Formula], other: tuple[str, Formula]) -> bool | None:
        o = a.outcomes[0]
        if makes[0] not in o.writes:
            return None
        if other[0] not in o.writes:
            return holds_never(a, other)
        return True

    def holds_never(a: Action, other: tuple[str, Formula]) -> bool:
        return all(not holds(other[1], {other[0]: k}) or not _pre_allows(a, other[0], k)
                   for k in model.var[other[0]].domain)

    def one_way(x: tuple[str, Formula], y: tuple[str, Formula]) -> bool:
        verdicts = [breaks(a, x, y) for a in acts]
        return all(v is not False for v in verdicts)

    if one_way((p, f), (q, g)) and one_way((q, g), (p, f)):
        return (f"no action makes one of them true while the other holds, and they do not hold together "
                f"at the start")
    return ""


def _pre_allows(a: Action, name: str, value: int) -> bool:
    """Some precondition clause of ``a`` allows ``name == value`` (the other variables free)."""
    for clause in a.precondition:
        ok = True
        for c in goal_conjuncts(clause.formula):
            if current_names(c) == {name} and not holds(c, {name: value}):
                ok = False
                break
        if ok:
            return True
    return False


def _values(vals: frozenset[int]) -> str:
    vs = sorted(vals)
    if not vs:
        return "no value"
    if len(vs) == 1:
        return str(vs[0])
    return "{" + ", ".join(map(str, vs)) + "}"


def _count(n: int, word: str) -> str:
    return f"{n} {word}" + ("" if n == 1 else "s")


def _pddl_hint(model: Model, name: str) -> list[str]:
    """For a problem read from PDDL: the schemas that add the atom's predicate (their groundings
    for this atom were dropped by the PDDL grounding, as none can ever apply)."""
    v = model.var[name]
    if not v.pos.file.endswith(".pddl") or v.pos.line <= 0:
        return []
    try:
        from pathlib import Path

        from adlne.pddl.parse import parse_domain

        domain = parse_domain(Path(v.pos.file).read_text(encoding="utf-8"), v.pos.file)
    except Exception:   # the hint is optional: an unreadable domain gives none
        return []
    pred = next((p for p in domain.predicates if p.pos == v.pos), None)
    if pred is None:
        return []
    adders = [a for a in domain.actions if a.effect is not None and pred.name in _added(a.effect)]
    if not adders:
        return [f"(no action schema of {Path(v.pos.file).name} adds ({pred.name} ...))"]
    names = ", ".join(f"{a.name} (line {a.pos.line})" for a in adders)
    return [f"(the schemas that add ({pred.name} ...), {names}, have no grounding that adds it and can "
            "ever apply: the PDDL grounding keeps only the actions relaxed reachability can apply)"]


def _added(effect: Any) -> set[str]:
    """Predicates an effect adds (``and``, ``oneof``, ``forall`` walked)."""
    from adlne.pddl import ast as A

    if isinstance(effect, A.Atom):
        return {effect.pred}
    if isinstance(effect, (A.EAnd, A.EOneOf)):
        return set().union(*(_added(e) for e in effect.args)) if effect.args else set()
    if isinstance(effect, A.EForall):
        return _added(effect.body)
    return set()

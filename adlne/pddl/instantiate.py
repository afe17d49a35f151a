"""Grounding a checked PDDL task: typed parameter bindings, DNF preconditions, outcome sets, pruning.

Bindings are enumerated parameter by parameter and cut as soon as a static literal or an
equality of the precondition's top-level conjunction is false (static predicates are those no
effect mentions; they are folded into constants). Then a relaxed reachability analysis over
all outcomes (the delete-relaxation of the all-outcomes determinisation, as in Fast Downward's
translator, Helmert 2009, "Concise finite-domain representations for PDDL planning tasks")
drops the actions that can never apply from the initial state, and atoms that are never true,
or true and never deleted, are folded as well, to a fixpoint. A ground effect is a list of
outcomes ``(add, delete)``: ``and`` multiplies the outcome lists of its parts, ``oneof``
concatenates them, and an atom both added and deleted is added (PDDL's delete-then-add).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from itertools import product
from typing import Callable, Iterator

from ..errors import LoadError
from ..model import NOWHERE, Pos
from . import ast as A
from .resolve import Tables

GAtom = tuple[str, tuple[str, ...]]
Lit = tuple[GAtom, bool]
Outcome = tuple[frozenset[GAtom], frozenset[GAtom]]

MAX_CLAUSES = 512
MAX_OUTCOMES = 1024


@dataclass(frozen=True)
class GroundAction:
    """One ground PDDL action: DNF precondition over fluent atoms and its outcomes (add, delete)."""

    schema: str
    args: tuple[str, ...]
    clauses: tuple[tuple[Lit, ...], ...]
    outcomes: tuple[Outcome, ...]
    pos: Pos = field(default=NOWHERE, compare=False)


@dataclass(frozen=True)
class GroundProblem:
    """The ground task: state atoms in order, the true ones initially, actions and a DNF goal."""

    tables: Tables
    atoms: tuple[GAtom, ...]
    init: frozenset[GAtom]
    actions: tuple[GroundAction, ...]
    goal: tuple[tuple[Lit, ...], ...]
    bindings: int = 0   # parameter bindings that passed the static checks


class _TooBig(Exception):
    pass


def instantiate(t: Tables) -> GroundProblem:
    """Ground every action schema, prune by static literals and relaxed reachability."""
    dom, prob = t.domain, t.problem
    init = frozenset((a.pred, a.args) for a in prob.init)
    written_preds = {a.pred for act in dom.actions if act.effect is not None
                     for a in _effect_atoms(act.effect)}
    static = frozenset(p for p in t.predicates if p not in written_preds)

    def fold_static(ga: GAtom) -> bool | None:
        return (ga in init) if ga[0] in static else None

    ground: list[GroundAction] = []
    n_bindings = 0
    for act in dom.actions:
        for env in _bindings(t, act, init, static):
            n_bindings += 1
            try:
                clauses = _dnf(act.precondition, env, False, fold_static, t) if act.precondition else [{}]
            except _TooBig:
                raise LoadError.at(act.pos, f"the precondition of action '{act.name}' has more than "
                                            f"{MAX_CLAUSES} DNF clauses for one binding; this is not supported") from None
            if not clauses:
                continue
            outs = _outcomes(act.effect, env, t) if act.effect is not None else [(frozenset(), frozenset())]
            if len(outs) > MAX_OUTCOMES:
                raise LoadError.at(act.pos, f"the effect of action '{act.name}' has {len(outs)} outcomes "
                                            f"(more than {MAX_OUTCOMES}); this is not supported")
            args = tuple(env[p.name] for p in act.params)
            ground.append(GroundAction(act.name, args, tuple(tuple(c.items()) for c in clauses),
                                       tuple((add, dele - add) for add, dele in outs), act.pos))
    try:
        goal = _dnf(prob.goal, {}, False, lambda ga: None, t) if prob.goal is not None else [{}]
    except _TooBig:
        raise LoadError.at(prob.goal_pos, f"the goal has more than {MAX_CLAUSES} DNF clauses; "
                                          "this is not supported") from None
    actions = _prune(ground, init)
    goal_atoms = {a for c in goal for a in c}
    atoms = {a for g in actions for add, dele in g.outcomes for a in add | dele} | goal_atoms
    index = {o: i for i, o in enumerate(t.objects)}
    order = sorted(atoms, key=lambda a: (t.predicate_order[a[0]], tuple(index[x] for x in a[1])))
    return GroundProblem(t, tuple(order), frozenset(a for a in order if a in init), tuple(actions),
                         tuple(tuple(c.items()) for c in goal), n_bindings)


# --- bindings ------------------------------------------------------------------------------------
def _bindings(t: Tables, act: A.ActionSchema, init: frozenset[GAtom],
              static: frozenset[str]) -> Iterator[dict[str, str]]:
    """Parameter bindings (in declaration order) passing the top-level static literals."""
    params = act.params
    if not params:   # ground literals are folded by _dnf
        yield {}
        return
    checks: list[list[Callable[[dict[str, str]], bool]]] = [[] for _ in params]
    pindex = {p.name: i for i, p in enumerate(params)}
    for lit, positive in _top_literals(act.precondition):
        if isinstance(lit, A.Atom) and lit.pred not in static:
            continue
        terms = (lit.args if isinstance(lit, A.Atom) else (lit.left, lit.right))
        last = max((pindex[x] for x in terms if x in pindex), default=-1)
        if any(x.startswith("?") and x not in pindex for x in terms):
            continue   # a quantified variable; checked after binding
        checks[max(last, 0)].append(_make_check(lit, positive, init))
    domains = [t.objects_of(p.types) for p in params]
    env: dict[str, str] = {}

    def rec(i: int) -> Iterator[dict[str, str]]:
        if i == len(params):
            yield dict(env)
            return
        for o in domains[i]:
            env[params[i].name] = o
            if all(c(env) for c in checks[i]):
                yield from rec(i + 1)
        env.pop(params[i].name, None)

    yield from rec(0)


def _make_check(lit: A.Atom | A.GEq, positive: bool, init: frozenset[GAtom]) -> Callable[[dict[str, str]], bool]:
    if isinstance(lit, A.GEq):
        return lambda env: (env.get(lit.left, lit.left) == env.get(lit.right, lit.right)) == positive
    return lambda env: (((lit.pred, tuple(env.get(x, x) for x in lit.args)) in init) == positive)


def _top_literals(g: A.GD | None) -> Iterator[tuple[A.Atom | A.GEq, bool]]:
    if isinstance(g, A.GAnd):
        for a in g.args:
            yield from _top_literals(a)
    elif isinstance(g, (A.Atom, A.GEq)):
        yield g, True
    elif isinstance(g, A.GNot) and isinstance(g.arg, (A.Atom, A.GEq)):
        yield g.arg, False


def _quant_bindings(t: Tables, params: tuple[A.Typed, ...], env: dict[str, str]) -> Iterator[dict[str, str]]:
    for combo in product(*(t.objects_of(p.types) for p in params)):
        inner = dict(env)
        inner.update({p.name: o for p, o in zip(params, combo)})
        yield inner


# --- preconditions and goals to DNF -----------------------------------------------------------
def _dnf(g: A.GD, env: dict[str, str], neg: bool, fold: Callable[[GAtom], bool | None],
         t: Tables) -> list[dict[GAtom, bool]]:
    """DNF of ``g`` (negated when ``neg``) under ``env``: [] is FALSE, [{}] is TRUE."""
    if isinstance(g, A.Atom):
        ga = (g.pred, tuple(env.get(x, x) for x in g.args))
        v = fold(ga)
        if v is None:
            return [{ga: not neg}]
        return [{}] if v != neg else []
    if isinstance(g, A.GEq):
        same = env.get(g.left, g.left) == env.get(g.right, g.right)
        return [{}] if same != neg else []
    if isinstance(g, A.GNot):
        return _dnf(g.arg, env, not neg, fold, t)
    if isinstance(g, A.GImply):
        parts = [(g.left, not neg), (g.right, neg)]
        sub = [_dnf(x, env, n, fold, t) for x, n in parts]
        return _and(sub) if neg else _or(sub)
    if isinstance(g, (A.GAnd, A.GOr)):
        sub = [_dnf(a, env, neg, fold, t) for a in g.args]
        return _and(sub) if isinstance(g, A.GAnd) != neg else _or(sub)
    if isinstance(g, A.GQuant):
        sub = [_dnf(g.body, e, neg, fold, t) for e in _quant_bindings(t, g.params, env)]
        return _and(sub) if (g.kind == "forall") != neg else _or(sub)
    raise AssertionError(f"unchecked node {g!r}")  # resolve() refuses Unsupported nodes


def _and(parts: list[list[dict[GAtom, bool]]]) -> list[dict[GAtom, bool]]:
    acc: list[dict[GAtom, bool]] = [{}]
    for part in parts:
        if not part:
            return []
        if part == [{}]:
            continue
        nxt: list[dict[GAtom, bool]] = []
        for c in acc:
            for d in part:
                if all(c.get(a, v) == v for a, v in d.items()):
                    merged = dict(c)
                    merged.update(d)
                    nxt.append(merged)
        acc = _dedupe(nxt)
        if len(acc) > MAX_CLAUSES:
            raise _TooBig
        if not acc:
            return []
    return acc


def _or(parts: list[list[dict[GAtom, bool]]]) -> list[dict[GAtom, bool]]:
    out: list[dict[GAtom, bool]] = []
    for part in parts:
        for c in part:
            if not c:
                return [{}]
            out.append(c)
    out = _dedupe(out)
    if len(out) > MAX_CLAUSES:
        raise _TooBig
    return out


def _dedupe(clauses: list[dict[GAtom, bool]]) -> list[dict[GAtom, bool]]:
    seen: set[frozenset] = set()
    keys = []
    for c in clauses:
        k = frozenset(c.items())
        if k not in seen:
            seen.add(k)
            keys.append((k, c))
    if len(keys) <= 64:   # drop clauses subsumed by a smaller one
        return [c for k, c in keys if not any(o < k for o, _ in keys)]
    return [c for _, c in keys]


# --- effects ---------------------------------------------------------------------------------------
def _outcomes(e: A.Effect, env: dict[str, str], t: Tables) -> list[Outcome]:
    if isinstance(e, A.Atom):
        return [(frozenset({(e.pred, tuple(env.get(x, x) for x in e.args))}), frozenset())]
    if isinstance(e, A.ENot):
        a = e.atom
        return [(frozenset(), frozenset({(a.pred, tuple(env.get(x, x) for x in a.args))}))]
    if isinstance(e, A.EOneOf):
        out: list[Outcome] = []
        for a in e.args:
            out.extend(_outcomes(a, env, t))
        return _dedupe_outcomes(out)
    if isinstance(e, A.EAnd):
        return _product([_outcomes(a, env, t) for a in e.args])
    if isinstance(e, A.EForall):
        return _product([_outcomes(e.body, inner, t) for inner in _quant_bindings(t, e.params, env)])
    raise AssertionError(f"unchecked node {e!r}")  # resolve() refuses Unsupported nodes


def _product(parts: list[list[Outcome]]) -> list[Outcome]:
    acc: list[Outcome] = [(frozenset(), frozenset())]
    for part in parts:
        acc = [(a1 | a2, d1 | d2) for a1, d1 in acc for a2, d2 in part]
        if len(acc) > MAX_OUTCOMES:
            return acc
    return _dedupe_outcomes(acc)


def _dedupe_outcomes(outs: list[Outcome]) -> list[Outcome]:
    seen: set[Outcome] = set()
    res = []
    for add, dele in outs:
        key = (add, dele - add)
        if key not in seen:
            seen.add(key)
            res.append((add, dele))
    return res


def _effect_atoms(e: A.Effect) -> Iterator[A.Atom]:
    if isinstance(e, A.Atom):
        yield e
    elif isinstance(e, A.ENot):
        yield e.atom
    elif isinstance(e, (A.EAnd, A.EOneOf)):
        for a in e.args:
            yield from _effect_atoms(a)
    elif isinstance(e, A.EForall):
        yield from _effect_atoms(e.body)


# --- reachability and constant folding ----------------------------------------------------------
def _prune(actions: list[GroundAction], init: frozenset[GAtom]) -> list[GroundAction]:
    """Drop actions unreachable in the relaxation and fold constant atoms, to a fixpoint."""
    while True:
        reached = _relaxed_reachable(actions, init)
        alive = [g for g, ok in zip(actions, reached[1]) if ok]
        true_atoms = reached[0]
        deleted = {a for g in alive for _, dele in g.outcomes for a in dele}
        const_true = {a for a in init if a not in deleted}
        changed = len(alive) != len(actions)
        out: list[GroundAction] = []
        for g in alive:
            clauses = []
            for c in g.clauses:
                if any((v and a not in true_atoms) or (not v and a in const_true) for a, v in c):
                    changed = True
                    continue
                kept = tuple((a, v) for a, v in c if not ((v and a in const_true) or (not v and a not in true_atoms)))
                changed |= len(kept) != len(c)
                clauses.append(kept)
            if not clauses:
                changed = True
                continue
            outs = _dedupe_outcomes([(frozenset(a for a in add if a not in const_true),
                                      frozenset(a for a in dele if a in true_atoms)) for add, dele in g.outcomes])
            changed |= len(outs) != len(g.outcomes) or outs != list(g.outcomes)
            out.append(GroundAction(g.schema, g.args, tuple(_dedupe_clauses(clauses)), tuple(outs), g.pos))
        actions = out
        if not changed:
            return actions


def _dedupe_clauses(clauses: list[tuple[Lit, ...]]) -> list[tuple[Lit, ...]]:
    if any(not c for c in clauses):
        return [()]
    seen: set[frozenset[Lit]] = set()
    res = []
    for c in clauses:
        k = frozenset(c)
        if k not in seen:
            seen.add(k)
            res.append(c)
    return res


def _relaxed_reachable(actions: list[GroundAction], init: frozenset[GAtom]) -> tuple[set[GAtom], list[bool]]:
    """Atoms reachable and actions applicable when deletes and negative preconditions are ignored."""
    reached: set[GAtom] = set(init)
    applicable = [False] * len(actions)
    waiting: dict[GAtom, list[tuple[int, int]]] = {}
    missing: dict[tuple[int, int], int] = {}
    queue: list[int] = []
    for i, g in enumerate(actions):
        for j, c in enumerate(g.clauses):
            need = {a for a, v in c if v and a not in reached}
            if not need:
                if not applicable[i]:
                    applicable[i] = True
                    queue.append(i)
                break
            missing[(i, j)] = len(need)
            for a in need:
                waiting.setdefault(a, []).append((i, j))
    while queue:
        i = queue.pop()
        for add, _ in actions[i].outcomes:
            for a in add:
                if a in reached:
                    continue
                reached.add(a)
                for key in waiting.pop(a, ()):
                    missing[key] -= 1
                    if missing[key] == 0 and not applicable[key[0]]:
                        applicable[key[0]] = True
                        queue.append(key[0])
    return reached, applicable

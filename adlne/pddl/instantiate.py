"""Grounding a checked PDDL task: typed bindings, DNF conditions, effects with conditions, costs.

Bindings are enumerated parameter by parameter and cut as soon as a static literal or an
equality of the precondition's top-level conjunction is false (static predicates are those no
effect mentions and no axiom defines; they are folded into constants). Derived predicates
(``:derived``, PDDL 2.2 axioms) are compiled away: an atom of a derived predicate is replaced by
its rule's body under the binding (so every backend sees ordinary conditions); a recursive rule
is refused with its place. Then a relaxed reachability analysis over all outcomes (the
delete-relaxation of the all-outcomes determinisation, as in Fast Downward's translator,
Helmert 2009, "Concise finite-domain representations for PDDL planning tasks") drops the actions
that can never apply from the initial state, and atoms that are never true, or true and never
deleted, are folded as well, to a fixpoint.

A ground effect is a list of outcomes; an outcome (``GEffect``) has unconditional adds and
deletes and conditional effects ``(clause, add, delete)`` whose clause is a conjunction of
literals over the state before the step. ``and`` multiplies the outcome lists of its parts,
``oneof`` concatenates them, ``when`` makes its body conditional (one conditional effect per
DNF clause of its condition), and an atom both added and deleted is added (PDDL's
delete-then-add, which Fast Downward also applies). The cost of a ground action is the sum of
its ``(increase (total-cost) ...)`` under ``(:metric minimize (total-cost))``, else 1.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from itertools import product
from typing import Callable, Iterator

from ..errors import LoadError
from ..grounding.collector import paused_collection
from ..grounding.reachability import MAX_JOIN, FactIndex, join
from ..limits import Deadline
from ..model import NOWHERE, Pos
from . import ast as A
from .resolve import Tables

GAtom = tuple[str, tuple[str, ...]]
Lit = tuple[GAtom, bool]
Clause = tuple[Lit, ...]

MAX_CLAUSES = 512
MAX_OUTCOMES = 1024


@dataclass(frozen=True)
class CondEffect:
    """``(when CLAUSE (and ADD (not DELETE)))`` of one ground action."""

    clause: Clause
    add: frozenset[GAtom]
    delete: frozenset[GAtom]


@dataclass(frozen=True)
class GEffect:
    """One outcome of a ground action: unconditional adds and deletes and conditional effects."""

    add: frozenset[GAtom] = frozenset()
    delete: frozenset[GAtom] = frozenset()
    conditional: tuple[CondEffect, ...] = ()

    def atoms(self) -> frozenset[GAtom]:
        """Every atom this outcome may change."""
        if not self.conditional:
            return self.add | self.delete
        out = set(self.add | self.delete)
        for c in self.conditional:
            out |= c.add | c.delete
        return frozenset(out)


@dataclass(frozen=True)
class GroundAction:
    """One ground PDDL action: DNF precondition over fluent atoms, its outcomes, its cost."""

    schema: str
    args: tuple[str, ...]
    clauses: tuple[Clause, ...]
    outcomes: tuple[GEffect, ...]
    pos: Pos = field(default=NOWHERE, compare=False)
    cost: int = 1


@dataclass(frozen=True)
class GroundProblem:
    """The ground task: state atoms in order, the true ones initially, actions and a DNF goal."""

    tables: Tables
    atoms: tuple[GAtom, ...]
    init: frozenset[GAtom]
    actions: tuple[GroundAction, ...]
    goal: tuple[Clause, ...]
    bindings: int = 0   # parameter bindings that passed the static checks


class _TooBig(Exception):
    pass


@dataclass
class _Context:
    """What grounding one task needs everywhere: the tables, the initial atoms, the statics."""

    t: Tables
    init: frozenset[GAtom]
    static: frozenset[str]
    #: per action schema, its outcomes over the parameters' names (``_effect_template``), or None
    templates: dict[str, list[GEffect] | None] = field(default_factory=dict)

    def fold(self, ga: GAtom) -> bool | None:
        """The constant value of a static atom, None for a fluent."""
        return (ga in self.init) if ga[0] in self.static else None


def instantiate(t: Tables, deadline: Deadline | None = None) -> GroundProblem:
    """Ground every action schema, prune by static literals and relaxed reachability."""
    with paused_collection():
        return _instantiate(t, deadline)


def _instantiate(t: Tables, deadline: Deadline | None) -> GroundProblem:
    deadline = deadline or Deadline.never()
    dom, prob = t.domain, t.problem
    written = {a.pred for act in dom.actions if act.effect is not None for a in effect_atoms(act.effect)}
    static = frozenset(p for p in t.predicates if p not in written and p not in t.derived)
    ctx = _Context(t, frozenset((a.pred, a.args) for a in prob.init), static)
    ground, n_bindings = _reachable_actions(ctx, deadline)
    goal = _goal(ctx)
    deadline.check("relaxed reachability of the PDDL actions")
    from .prune import prune

    actions = prune(ground, ctx.init)
    goal_atoms = {a for c in goal for a, _ in c}
    atoms: set[GAtom] = set(goal_atoms)
    for g in actions:
        for c in g.clauses:
            atoms.update(a for a, _ in c)
        for o in g.outcomes:
            atoms |= o.atoms()
            for ce in o.conditional:
                atoms.update(a for a, _ in ce.clause)
    index = {o: i for i, o in enumerate(t.objects)}
    order = sorted(atoms, key=lambda a: (t.predicate_order[a[0]], tuple(index[x] for x in a[1])))
    return GroundProblem(t, tuple(order), frozenset(a for a in order if a in ctx.init), tuple(actions),
                         tuple(goal), n_bindings)


def _reachable_actions(ctx: _Context, deadline: Deadline) -> tuple[list[GroundAction], int]:
    """The ground actions relaxed reachability reaches (``adlne.grounding.reachability``), in order.

    Each pass joins every schema's positive top-level preconditions with the facts reached so
    far; the add effects of the new ground actions (conditional ones too: an over-approximation,
    which ``_prune`` then tightens) are reached at once; passes repeat until nothing is new.
    The actions are returned by schema, then by their arguments in declaration order.
    """
    schemas = ctx.t.domain.actions
    facts = FactIndex(sorted(ctx.init))
    seen: list[set[tuple[str, ...]]] = [set() for _ in schemas]
    found: list[tuple[int, tuple[int, ...], GroundAction]] = []
    rank = {o: i for i, o in enumerate(ctx.t.objects)}
    n_bindings = 0
    changed = True
    while changed:
        changed = False
        for si, act in enumerate(schemas):
            for env in _bindings(ctx, act, facts):
                key = tuple(env[p.name] for p in act.params)
                if key in seen[si]:
                    continue
                seen[si].add(key)
                n_bindings += 1
                if not n_bindings & 255:
                    deadline.progress("grounding PDDL actions", n_bindings)
                g = _ground_action(ctx, act, env)
                if g is None:
                    continue
                found.append((si, tuple(rank[x] for x in key), g))
                for o in g.outcomes:
                    for a in o.add | frozenset().union(*(ce.add for ce in o.conditional)):
                        changed |= facts.add(a)
    found.sort(key=lambda x: (x[0], x[1]))
    return [g for _, _, g in found], n_bindings


def _ground_action(ctx: _Context, act: A.ActionSchema, env: dict[str, str]) -> GroundAction | None:
    """One binding of ``act``: None when its precondition is false under the statics."""
    try:
        clauses = _dnf(act.precondition, env, False, ctx, frozenset()) if act.precondition else [{}]
    except _TooBig:
        raise LoadError.at(act.pos, f"the precondition of action '{act.name}' has more than "
                                    f"{MAX_CLAUSES} DNF clauses for one binding; this is not supported") from None
    if not clauses:
        return None
    if act.effect is None:
        outs = [GEffect()]
    else:
        outs = _templated_outcomes(act, env, ctx)
    if len(outs) > MAX_OUTCOMES:
        raise LoadError.at(act.pos, f"the effect of action '{act.name}' has {len(outs)} outcomes "
                                    f"(more than {MAX_OUTCOMES}); this is not supported")
    cost = _cost(act, env, ctx) if ctx.t.metric else 1
    if cost is None:
        return None
    args = tuple(env[p.name] for p in act.params)
    return GroundAction(act.name, args, tuple(tuple(c.items()) for c in clauses),
                        tuple(_normalise(o) for o in outs), act.pos, cost)


def _goal(ctx: _Context) -> list[Clause]:
    prob = ctx.t.problem
    try:
        goal = _dnf(prob.goal, {}, False, ctx, frozenset()) if prob.goal is not None else [{}]
    except _TooBig:
        raise LoadError.at(prob.goal_pos, f"the goal has more than {MAX_CLAUSES} DNF clauses; "
                                          "this is not supported") from None
    return [tuple(c.items()) for c in goal]


def _cost(act: A.ActionSchema, env: dict[str, str], ctx: _Context) -> int | None:
    """The sum of the action's ``(increase (total-cost) ...)`` under ``env``.

    None when a cost term has no value in ``:init``: as in Fast Downward's translator, whose
    reachability rules require the term, such a binding is not an action of the task.
    """
    total = 0
    stack: list[A.Effect] = [act.effect] if act.effect is not None else []
    while stack:
        e = stack.pop()
        if isinstance(e, A.EIncrease):
            if isinstance(e.amount, int):
                total += e.amount
                continue
            key = (e.amount.pred, tuple(env.get(x, x) for x in e.amount.args))
            if key not in ctx.t.numeric:
                return None
            total += ctx.t.numeric[key]
        elif isinstance(e, (A.EAnd, A.EOneOf)):
            stack.extend(e.args)
        elif isinstance(e, (A.EForall, A.EWhen)) and any(isinstance(x, A.EIncrease) for x, _ in _walk(e.body)):
            what = "inside `forall`" if isinstance(e, A.EForall) else "inside `when` (conditional costs)"
            raise LoadError.at(e.pos, f"action costs {what} are not supported")
    return total


def _walk(e: A.Effect) -> Iterator[tuple[A.Effect, None]]:
    stack = [e]
    while stack:
        x = stack.pop()
        yield x, None
        if isinstance(x, (A.EAnd, A.EOneOf)):
            stack.extend(x.args)
        elif isinstance(x, (A.EForall, A.EWhen)):
            stack.append(x.body)


# --- bindings ------------------------------------------------------------------------------------
def _bindings(ctx: _Context, act: A.ActionSchema, facts: FactIndex) -> Iterator[dict[str, str]]:
    """Parameter bindings whose positive top-level preconditions are reached facts, of the right
    types, passing the static negative literals and equalities of the top-level conjunction."""
    params = act.params
    if not params:   # ground literals are folded by _dnf
        yield {}
        return
    pnames = {p.name for p in params}
    positive: list[tuple[str, tuple[str, ...]]] = []
    checks: list[Callable[[dict[str, str]], bool]] = []
    for lit, is_positive in _top_literals(act.precondition):
        terms = lit.args if isinstance(lit, A.Atom) else (lit.left, lit.right)
        if any(x.startswith("?") and x not in pnames for x in terms):
            continue   # a quantified variable; checked after binding
        if isinstance(lit, A.Atom) and lit.pred in ctx.t.derived:
            continue
        if isinstance(lit, A.Atom) and is_positive:
            positive.append((lit.pred, lit.args))
        elif isinstance(lit, A.GEq) or lit.pred in ctx.static:
            checks.append(_make_check(lit, is_positive, ctx.init))
    types = {p.name: frozenset(p.types) for p in params}
    joined = {t for _, terms in positive[:MAX_JOIN] for t in terms if t in pnames}
    open_params = [p for p in params if p.name not in joined]
    object_types = ctx.t.object_types
    for env in join(positive, facts):
        if any(not (object_types[env[v]] & types[v]) for v in joined):
            continue
        for combo in product(*(ctx.t.objects_of(p.types) for p in open_params)):
            full = dict(env)
            full.update({p.name: o for p, o in zip(open_params, combo)})
            if all(c(full) for c in checks):
                yield full


def _make_check(lit: A.Atom | A.GEq, positive: bool, init: frozenset[GAtom]) -> Callable[[dict[str, str]], bool]:
    if isinstance(lit, A.GEq):
        return lambda env: (env.get(lit.left, lit.left) == env.get(lit.right, lit.right)) == positive
    return lambda env: (((lit.pred, tuple(env.get(x, x) for x in lit.args)) in init) == positive)


def _top_literals(g: A.GD | None) -> Iterator[tuple[A.Atom | A.GEq, bool]]:
    stack = [g]
    while stack:
        x = stack.pop()
        if isinstance(x, A.GAnd):
            stack.extend(x.args)
        elif isinstance(x, (A.Atom, A.GEq)):
            yield x, True
        elif isinstance(x, A.GNot) and isinstance(x.arg, (A.Atom, A.GEq)):
            yield x.arg, False


def _quant_bindings(t: Tables, params: tuple[A.Typed, ...], env: dict[str, str]) -> Iterator[dict[str, str]]:
    for combo in product(*(t.objects_of(p.types) for p in params)):
        inner = dict(env)
        inner.update({p.name: o for p, o in zip(params, combo)})
        yield inner


# --- preconditions and goals to DNF -----------------------------------------------------------
def _dnf(g: A.GD, env: dict[str, str], neg: bool, ctx: _Context,
         expanding: frozenset[str]) -> list[dict[GAtom, bool]]:
    """DNF of ``g`` (negated when ``neg``) under ``env``: [] is FALSE, [{}] is TRUE.

    ``expanding`` holds the derived predicates whose rules are being substituted (a cycle is a
    recursive axiom, which is refused).
    """
    if isinstance(g, A.Atom):
        if g.pred in ctx.t.derived:
            return _derived(g, env, neg, ctx, expanding)
        ga = (g.pred, tuple(env.get(x, x) for x in g.args))
        v = ctx.fold(ga)
        if v is None:
            return [{ga: not neg}]
        return [{}] if v != neg else []
    if isinstance(g, A.GEq):
        same = env.get(g.left, g.left) == env.get(g.right, g.right)
        return [{}] if same != neg else []
    if isinstance(g, A.GNot):
        return _dnf(g.arg, env, not neg, ctx, expanding)
    if isinstance(g, A.GImply):
        parts = [(g.left, not neg), (g.right, neg)]
        sub = [_dnf(x, env, n, ctx, expanding) for x, n in parts]
        return _and(sub) if neg else _or(sub)
    if isinstance(g, (A.GAnd, A.GOr)):
        sub = [_dnf(a, env, neg, ctx, expanding) for a in g.args]
        return _and(sub) if isinstance(g, A.GAnd) != neg else _or(sub)
    if isinstance(g, A.GQuant):
        sub = [_dnf(g.body, e, neg, ctx, expanding) for e in _quant_bindings(ctx.t, g.params, env)]
        return _and(sub) if (g.kind == "forall") != neg else _or(sub)
    raise AssertionError(f"unchecked node {g!r}")  # resolve() refuses Unsupported nodes


def _derived(g: A.Atom, env: dict[str, str], neg: bool, ctx: _Context,
             expanding: frozenset[str]) -> list[dict[GAtom, bool]]:
    """The DNF of a derived atom: its rule's body with the rule's parameters bound to its arguments."""
    rule = ctx.t.derived[g.pred]
    if g.pred in expanding:
        raise LoadError.at(rule.pos, f"the derived predicate '{g.pred}' is recursive (its rule uses it, "
                                     "directly or through other rules); recursive axioms are not supported")
    inner = {p.name: env.get(x, x) for p, x in zip(rule.params, g.args)}
    return _dnf(rule.body, inner, neg, ctx, expanding | {g.pred})


def _and(parts: list[list[dict[GAtom, bool]]]) -> list[dict[GAtom, bool]]:
    """The conjunction of DNFs; single-clause parts are merged first, in linear time."""
    base: dict[GAtom, bool] = {}
    multi: list[list[dict[GAtom, bool]]] = []
    for part in parts:
        if not part:
            return []
        if len(part) == 1:
            for a, v in part[0].items():
                if base.setdefault(a, v) != v:
                    return []
        else:
            multi.append(part)
    acc: list[dict[GAtom, bool]] = [base]
    for part in multi:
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
def _outcomes(e: A.Effect, env: dict[str, str], ctx: _Context) -> list[GEffect]:
    if isinstance(e, A.Atom):
        return [GEffect(add=frozenset({(e.pred, tuple(env.get(x, x) for x in e.args))}))]
    if isinstance(e, A.ENot):
        a = e.atom
        return [GEffect(delete=frozenset({(a.pred, tuple(env.get(x, x) for x in a.args))}))]
    if isinstance(e, A.EIncrease):
        return [GEffect()]
    if isinstance(e, A.EOneOf):
        out: list[GEffect] = []
        for a in e.args:
            out.extend(_outcomes(a, env, ctx))
        return _dedupe_outcomes(out)
    if isinstance(e, A.EAnd):
        return _product([_outcomes(a, env, ctx) for a in e.args])
    if isinstance(e, A.EForall):
        return _product([_outcomes(e.body, inner, ctx) for inner in _quant_bindings(ctx.t, e.params, env)])
    if isinstance(e, A.EWhen):
        return [_when(e, env, ctx)]
    raise AssertionError(f"unchecked node {e!r}")  # resolve() refuses Unsupported nodes


def _templated_outcomes(act: A.ActionSchema, env: dict[str, str], ctx: _Context) -> list[GEffect]:
    """``_outcomes(act.effect, env)`` from the schema's outcomes over its parameters' names.

    Without ``forall`` and ``when`` an effect's outcomes do not depend on the binding except
    through the atoms' arguments, so they are built once per schema (``_outcomes`` with every
    parameter bound to its own name) and each binding only renames them; the renamed list is
    deduplicated again (two outcomes may meet under a binding), which keeps the first of equal
    outcomes in the same order as ``_outcomes`` (the first of equals in a product is a product
    of firsts). Schemas with ``forall`` or ``when``, or over ``MAX_OUTCOMES``, use ``_outcomes``.
    """
    if act.name not in ctx.templates:
        plain = not any(isinstance(x, (A.EForall, A.EWhen)) for x, _ in _walk(act.effect))
        names = {p.name: p.name for p in act.params}
        outs = _outcomes(act.effect, names, ctx) if plain else None
        ctx.templates[act.name] = outs if outs is not None and len(outs) <= MAX_OUTCOMES else None
    template = ctx.templates[act.name]
    if template is None:
        return _outcomes(act.effect, env, ctx)

    def rename(atoms: frozenset[GAtom]) -> frozenset[GAtom]:
        return frozenset((pred, tuple(env.get(x, x) for x in args)) for pred, args in atoms)

    outs = [GEffect(rename(o.add), rename(o.delete)) for o in template]
    return outs if len(outs) == 1 else _dedupe_outcomes(outs)


def _when(e: A.EWhen, env: dict[str, str], ctx: _Context) -> GEffect:
    """``(when C E)``: E's effects conditional on each DNF clause of C (and on E's own conditions)."""
    try:
        clauses = _dnf(e.condition, env, False, ctx, frozenset())
    except _TooBig:
        raise LoadError.at(e.pos, f"the condition of a `when` has more than {MAX_CLAUSES} DNF clauses "
                                  "for one binding; this is not supported") from None
    body = _outcomes(e.body, env, ctx)
    if len(body) != 1:
        raise LoadError.at(e.pos, "`oneof` inside `when` is not supported (write the `when` inside "
                                  "each outcome of the `oneof`)")
    (inner,) = body
    conditional: list[CondEffect] = []
    for c in clauses:
        items = tuple(c.items())
        if inner.add or inner.delete:
            conditional.append(CondEffect(items, inner.add, inner.delete))
        for ce in inner.conditional:
            merged = dict(c)
            if all(merged.setdefault(a, v) == v for a, v in ce.clause):
                conditional.append(CondEffect(tuple(merged.items()), ce.add, ce.delete))
    return GEffect(conditional=tuple(conditional))


def _product(parts: list[list[GEffect]]) -> list[GEffect]:
    acc: list[GEffect] = [GEffect()]
    for part in parts:
        if len(part) == 1 and len(acc) == 1:   # the common deterministic case, without copies per part
            (x,), (y,) = acc, part
            acc = [GEffect(x.add | y.add, x.delete | y.delete, x.conditional + y.conditional)]
            continue
        acc = [GEffect(x.add | y.add, x.delete | y.delete, x.conditional + y.conditional)
               for x in acc for y in part]
        if len(acc) > MAX_OUTCOMES:
            return acc
    return _dedupe_outcomes(acc)


def _normalise(o: GEffect) -> GEffect:
    """Unconditional conditional effects merged in; an atom added and deleted is added."""
    if not o.conditional and o.add.isdisjoint(o.delete):
        return o   # already normal (the common case: no `when`)
    add, delete = set(o.add), set(o.delete)
    conditional = []
    for ce in o.conditional:
        if not ce.clause:
            add |= ce.add
            delete |= ce.delete
        else:
            conditional.append(ce)
    delete -= add
    return GEffect(frozenset(add), frozenset(delete), tuple(dict.fromkeys(conditional)))


def _dedupe_outcomes(outs: list[GEffect]) -> list[GEffect]:
    seen: set[GEffect] = set()
    res = []
    for o in outs:
        key = _normalise(o)
        if key not in seen:
            seen.add(key)
            res.append(o)
    return res


def effect_atoms(e: A.Effect) -> Iterator[A.Atom]:
    """Every atom an effect may add or delete."""
    for x, _ in _walk(e):
        if isinstance(x, A.Atom):
            yield x
        elif isinstance(x, A.ENot):
            yield x.atom

"""Name resolution and checks of a PDDL domain and problem: types, objects, predicates, scopes.

Every undeclared type, object, predicate or variable, every arity mismatch, and every construct
we do not support becomes an error diagnostic (file, line, column); all of them are collected
and raised together as one ``LoadError``.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from typing import Iterable, Iterator

from ..errors import Diagnostic, LoadError
from ..model import Pos
from . import ast as A

log = logging.getLogger(__name__)

ROOT_TYPE = "object"


@dataclass(frozen=True)
class Tables:
    """What the names of a domain and problem stand for, after the checks."""

    domain: A.Domain
    problem: A.Problem
    objects: tuple[str, ...]                                  # declaration order: constants, then objects
    object_types: dict[str, frozenset[str]]                   # object -> every type it belongs to
    predicates: dict[str, A.Predicate]
    predicate_order: dict[str, int]

    def objects_of(self, types: tuple[str, ...]) -> tuple[str, ...]:
        """Objects of any of ``types`` (an ``either`` list), in declaration order."""
        want = set(types)
        return tuple(o for o in self.objects if self.object_types[o] & want)


def resolve(domain: A.Domain, problem: A.Problem) -> Tables:
    """Check the pair and build the tables; raises ``LoadError`` with every problem found."""
    errs: list[Diagnostic] = []

    def err(pos: Pos, msg: str, expected: str = "") -> None:
        errs.append(Diagnostic("error", msg, pos, expected))

    for u in domain.unsupported + problem.unsupported:
        err(u.pos, f"{u.what} are not supported")
    if problem.domain_name and problem.domain_name != domain.name:
        err(problem.domain_pos, f"the problem is for domain '{problem.domain_name}', "
                                f"but the domain file defines '{domain.name}'")

    # --- types -----------------------------------------------------------------------------
    parents: dict[str, set[str]] = {ROOT_TYPE: set()}
    for t in domain.types:
        parents.setdefault(t.name, set()).update(p for p in t.types if p != t.name)
        for p in t.types:
            parents.setdefault(p, set())
    for t, ps in parents.items():
        if t != ROOT_TYPE and not ps:
            ps.add(ROOT_TYPE)
    ancestors = {t: _ancestors(t, parents) for t in parents}

    def check_types(typed: Iterable[A.Typed], what: str) -> None:
        for x in typed:
            for t in x.types:
                if t not in parents:
                    hint = "" if domain.has_types_section else " (the domain has no :types section)"
                    err(x.type_pos, f"undeclared type '{t}' of {what} '{x.name}'{hint}",
                        "a type declared in :types, or 'object'")

    # --- objects -----------------------------------------------------------------------------
    object_types: dict[str, set[str]] = {}
    order: list[str] = []
    for where, items in (("constant", domain.constants), ("object", problem.objects)):
        check_types(items, where)
        for o in items:
            declared = {t for t in o.types if t in parents}
            closure = set().union(*(ancestors[t] for t in declared)) if declared else {ROOT_TYPE}
            if o.name in object_types:
                if not closure <= object_types[o.name]:
                    log.warning("%s: %s '%s' is declared again with type %s; it has both types",
                                o.pos, where, o.name, " ".join(o.types))
                object_types[o.name] |= closure
            else:
                object_types[o.name] = closure
                order.append(o.name)

    # --- predicates --------------------------------------------------------------------------
    preds: dict[str, A.Predicate] = {}
    for p in domain.predicates:
        if p.name in preds:
            err(p.pos, f"predicate '{p.name}' is declared twice (first at {preds[p.name].pos})")
            continue
        if p.name == "=":
            err(p.pos, "'=' is built in and cannot be declared as a predicate")
        check_types(p.params, f"a parameter of predicate '{p.name}', the parameter")
        preds[p.name] = p

    def check_atom(a: A.Atom, scope: frozenset[str], where: str) -> None:
        decl = preds.get(a.pred)
        if decl is None:
            err(a.pos, f"undeclared predicate '{a.pred}' in {where}", "a predicate declared in :predicates")
        elif len(decl.params) != len(a.args):
            err(a.pos, f"predicate '{a.pred}' takes {len(decl.params)} argument(s), "
                       f"{len(a.args)} given in {where}")
        for arg, pos in zip(a.args, a.arg_pos or (a.pos,) * len(a.args)):
            check_term(arg, pos, scope, where)

    def check_term(arg: str, pos: Pos, scope: frozenset[str], where: str) -> None:
        if arg.startswith("?"):
            if arg not in scope:
                err(pos, f"unbound variable '{arg}' in {where}", "a parameter or a quantified variable")
        elif arg not in object_types:
            err(pos, f"undeclared object or constant '{arg}' in {where}",
                "an object of the problem or a constant of the domain")

    def check_gd(g: A.GD, scope: frozenset[str], where: str) -> None:
        for node, sc in _walk_gd(g, scope):
            if isinstance(node, A.Atom):
                check_atom(node, sc, where)
            elif isinstance(node, A.GEq):
                for arg, pos in zip((node.left, node.right), node.arg_pos or (node.pos, node.pos)):
                    check_term(arg, pos, sc, where)
            elif isinstance(node, A.GQuant):
                check_types(node.params, "quantified variable")
            elif isinstance(node, A.Unsupported):
                err(node.pos, f"{node.what} are not supported in {where}")

    def check_eff(e: A.Effect, scope: frozenset[str], where: str) -> None:
        for node, sc in _walk_eff(e, scope):
            if isinstance(node, A.Atom):
                check_atom(node, sc, where)
            elif isinstance(node, A.EForall):
                check_types(node.params, "quantified variable")
            elif isinstance(node, A.Unsupported):
                err(node.pos, f"{node.what} are not supported in {where}")

    seen_actions: dict[str, Pos] = {}
    for act in domain.actions:
        where = f"action '{act.name}'"
        if act.name in seen_actions:
            err(act.pos, f"action '{act.name}' is defined twice (first at {seen_actions[act.name]})")
        seen_actions[act.name] = act.pos
        names = [p.name for p in act.params]
        for p in act.params:
            if names.count(p.name) > 1:
                err(p.pos, f"parameter '{p.name}' of {where} is declared twice")
        check_types(act.params, f"a parameter of {where}, the parameter")
        scope = frozenset(names)
        if act.precondition is not None:
            check_gd(act.precondition, scope, f"the precondition of {where}")
        if act.effect is not None:
            check_eff(act.effect, scope, f"the effect of {where}")

    for fact in problem.init:
        check_atom(fact, frozenset(), "the initial state")
    if problem.goal is None:
        err(problem.pos, "the problem has no :goal", "(:goal ...)")
    else:
        check_gd(problem.goal, frozenset(), "the goal")

    if errs:
        raise LoadError(errs)
    return Tables(domain, problem, tuple(order), {o: frozenset(t) for o, t in object_types.items()},
                  preds, {p.name: i for i, p in enumerate(domain.predicates)})


def _ancestors(t: str, parents: dict[str, set[str]]) -> frozenset[str]:
    out: set[str] = set()
    stack = [t]
    while stack:
        x = stack.pop()
        if x not in out:
            out.add(x)
            stack.extend(parents.get(x, ()))
    return frozenset(out)


def _walk_gd(g: A.GD, scope: frozenset[str]) -> Iterator[tuple[A.GD, frozenset[str]]]:
    yield g, scope
    if isinstance(g, (A.GAnd, A.GOr)):
        for a in g.args:
            yield from _walk_gd(a, scope)
    elif isinstance(g, A.GNot):
        yield from _walk_gd(g.arg, scope)
    elif isinstance(g, A.GImply):
        yield from _walk_gd(g.left, scope)
        yield from _walk_gd(g.right, scope)
    elif isinstance(g, A.GQuant):
        yield from _walk_gd(g.body, scope | {p.name for p in g.params})


def _walk_eff(e: A.Effect, scope: frozenset[str]) -> Iterator[tuple[A.Effect | A.Atom, frozenset[str]]]:
    yield e, scope
    if isinstance(e, (A.EAnd, A.EOneOf)):
        for a in e.args:
            yield from _walk_eff(a, scope)
    elif isinstance(e, A.ENot):
        yield e.atom, scope
    elif isinstance(e, A.EForall):
        yield from _walk_eff(e.body, scope | {p.name for p in e.params})

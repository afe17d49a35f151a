"""Relaxed reachability and constant folding of ground PDDL actions, to a fixpoint.

Actions that can never apply from the initial state when deletes and negative conditions are
ignored are dropped; atoms that are never true, or true and never deleted, are folded into their
constant value, which can make more actions unreachable, until nothing changes (as Fast
Downward's translator simplifies its ground task, Helmert 2009).
"""

from __future__ import annotations

from .instantiate import Clause, CondEffect, GAtom, GEffect, GroundAction, Lit, _dedupe_outcomes, _normalise


def prune(actions: list[GroundAction], init: frozenset[GAtom]) -> list[GroundAction]:
    """Drop actions unreachable in the relaxation and fold constant atoms, to a fixpoint."""
    while True:
        true_atoms, reached = _relaxed_reachable(actions, init)
        alive = [g for g, ok in zip(actions, reached) if ok]
        deleted = set()
        for g in alive:
            for o in g.outcomes:
                deleted |= o.delete
                for ce in o.conditional:
                    deleted |= ce.delete
        const_true = frozenset(a for a in init if a not in deleted)
        out = [f for g in alive if (f := _fold_action(g, true_atoms, const_true)) is not None]
        if len(out) == len(actions) and out == actions:
            return actions
        actions = out


def _fold_clause(c: Clause, true_atoms: set[GAtom], const_true: frozenset[GAtom]) -> Clause | None:
    """The clause without its constant literals; None when one is constantly false."""
    if any((v and a not in true_atoms) or (not v and a in const_true) for a, v in c):
        return None
    if not any((v and a in const_true) or (not v and a not in true_atoms) for a, v in c):
        return c   # nothing constant: the same clause (so an unchanged action stays the same object)
    return tuple((a, v) for a, v in c if not ((v and a in const_true) or (not v and a not in true_atoms)))


def _fold_action(g: GroundAction, true_atoms: set[GAtom], const_true: frozenset[GAtom]) -> GroundAction | None:
    clauses = [k for c in g.clauses if (k := _fold_clause(c, true_atoms, const_true)) is not None]
    if not clauses:
        return None
    if (len(clauses) == len(g.clauses) and all(k is c for k, c in zip(clauses, g.clauses))
            and all(_unchanged(o, true_atoms, const_true) for o in g.outcomes)):
        return g   # nothing to fold (the same object, so that ``prune`` sees the fixpoint at once)
    outs = []
    for o in g.outcomes:
        conditional = []
        for ce in o.conditional:
            k = _fold_clause(ce.clause, true_atoms, const_true)
            if k is not None:
                conditional.append(CondEffect(k, frozenset(a for a in ce.add if a not in const_true),
                                              frozenset(a for a in ce.delete if a in true_atoms)))
        outs.append(_normalise(GEffect(frozenset(a for a in o.add if a not in const_true),
                                       frozenset(a for a in o.delete if a in true_atoms),
                                       tuple(ce for ce in conditional if ce.add or ce.delete))))
    return GroundAction(g.schema, g.args, tuple(_dedupe_clauses(clauses)), tuple(_dedupe_outcomes(outs)),
                        g.pos, g.cost)


def _unchanged(o: GEffect, true_atoms: set[GAtom], const_true: frozenset[GAtom]) -> bool:
    """Folding leaves outcome ``o`` as it is: no conditional effect, no constant add, no vain delete."""
    return (not o.conditional and o.add.isdisjoint(const_true) and all(a in true_atoms for a in o.delete))


def _dedupe_clauses(clauses: list[Clause]) -> list[Clause]:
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
    """Atoms reachable and actions applicable when deletes and negative conditions are ignored.

    Units wait for their missing positive atoms: a precondition clause of an action, and a
    conditional effect (which also waits for its action to apply).
    """
    reached: set[GAtom] = set()
    applicable = [False] * len(actions)
    waiting: dict[GAtom, list[tuple[int, int]]] = {}
    missing: dict[tuple[int, int], int] = {}
    cond_units: list[list[tuple[int, frozenset[GAtom]]]] = [[] for _ in actions]
    queue: list[GAtom] = list(init)

    def wait(key: tuple[int, int], clause: Clause) -> bool:
        need = {a for a, v in clause if v and a not in reached}
        missing[key] = len(need)
        for a in need:
            waiting.setdefault(a, []).append(key)
        return not need

    def fire(i: int) -> None:
        for add in (o.add for o in actions[i].outcomes):
            queue.extend(a for a in add if a not in reached)
        for k, add in cond_units[i]:
            if missing[(i, -1 - k)] == 0:
                queue.extend(a for a in add if a not in reached)

    for i, g in enumerate(actions):
        for o in g.outcomes:
            for ce in o.conditional:
                k = len(cond_units[i])
                cond_units[i].append((k, ce.add))
                wait((i, -1 - k), ce.clause)
    for i, g in enumerate(actions):
        for j, c in enumerate(g.clauses):
            if wait((i, j), c) and not applicable[i]:
                applicable[i] = True
                fire(i)
    while queue:
        a = queue.pop()
        if a in reached:
            continue
        reached.add(a)
        for key in waiting.pop(a, ()):
            missing[key] -= 1
            if missing[key]:
                continue
            i, j = key
            if j >= 0 and not applicable[i]:
                applicable[i] = True
                fire(i)
            elif j < 0 and applicable[i]:
                queue.extend(x for x in cond_units[i][-1 - j][1] if x not in reached)
    return reached, applicable

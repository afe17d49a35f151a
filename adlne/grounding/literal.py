"""Operators of *literal* actions directly, without the Shannon expansion of ``ground``.

Most actions, and every action read from PDDL, are literal: every variable they mention is a
Boolean, each precondition clause is a conjunction of literals, and each outcome is a
conjunction of ``p'`` / ``!p'`` and of conditional assignments ``p' <-> F`` with ``F`` over the
current state. ``adlne.pddl.to_model`` writes a PDDL conditional effect as
``p' <-> (A1 | ... | Ak | (p & !(D1 | ... | Dm)))`` (the ``A`` add ``p``, the ``D`` delete it;
without the ``p & ...`` disjunct ``p`` is deleted unless an ``A`` holds), which becomes
conditional effects ``A_i -> p`` and ``D_j -> !p`` (deletes before adds gives exactly ``F``).
Any other ``F`` is split into the clauses of ``F`` (add) and of ``!F`` (delete), within a
size limit. Such an action grounds to one operator per precondition clause, in time linear in
its size, with the same meaning as the general grounding (which would split on every variable
of ``F``, exponential in the number of conditional effects).
"""

from __future__ import annotations

from ..expr import FALSE, TRUE, And, Formula, Iff, Not, Or, Var
from ..model import Action, Outcome
from ..expr import conjuncts
from .simplify import Env, reduce_formula

MAX_SPLIT = 64

Literals = tuple[frozenset[str], frozenset[str]]      # (true names, false names)
# an operator by atom names: (pre_pos, pre_neg, add, delete, effects)
NamedEffect = tuple[frozenset[str], frozenset[str], frozenset[str], frozenset[str]]
NamedOperator = tuple[frozenset[str], frozenset[str], frozenset[str], frozenset[str], tuple[NamedEffect, ...]]


def literal_clause(f: Formula, booleans: frozenset[str]) -> Literals | None:
    """``f`` as a conjunction of Boolean literals over the current state; None when it is not one."""
    pos: set[str] = set()
    neg: set[str] = set()
    for c in conjuncts(f):
        if c == TRUE:
            continue
        if isinstance(c, Var) and not c.primed and c.name in booleans:
            pos.add(c.name)
        elif isinstance(c, Not) and isinstance(c.arg, Var) and not c.arg.primed and c.arg.name in booleans:
            neg.add(c.arg.name)
        else:
            return None
    if pos & neg:
        return frozenset(), frozenset({"<false>"})   # contradictory: the caller drops it
    return frozenset(pos), frozenset(neg)


def _clauses(f: Formula, booleans: frozenset[str]) -> list[Literals] | None:
    """``f`` as a disjunction of literal clauses (FALSE: []); None when it is not one."""
    if f == FALSE:
        return []
    parts = f.args if isinstance(f, Or) else (f,)
    out = []
    for d in parts:
        c = literal_clause(d, booleans)
        if c is None:
            return None
        out.append(c)
    return out


def _negated(clauses: list[Literals]) -> list[Literals] | None:
    """The clauses of the negation of a disjunction of clauses (a product), within ``MAX_SPLIT``."""
    acc: list[Literals] = [(frozenset(), frozenset())]
    for pos, neg in clauses:
        nxt = []
        for p0, n0 in acc:
            nxt += [(p0, n0 | {a}) for a in pos if a not in p0]
            nxt += [(p0 | {a}, n0) for a in neg if a not in n0]
        acc = nxt
        if len(acc) > MAX_SPLIT:
            return None
    return acc


def conditional_assignment(name: str, f: Formula, booleans: frozenset[str]
                           ) -> tuple[list[Literals], list[Literals]] | None:
    """The conditions that add and that delete ``name`` for ``name' <-> f`` (None: not literal)."""
    keep = Var(name)
    adds: list[Formula] = []
    dels: list[Literals] | None = None
    for d in (f.args if isinstance(f, Or) else (f,)):
        if d == keep:
            dels = []
        elif isinstance(d, And) and keep in d.args and len(d.args) == 2:
            other = d.args[0] if d.args[1] == keep else d.args[1]
            if not isinstance(other, Not):
                return _generic(f, booleans)
            found = _clauses(other.arg, booleans)
            if found is None:
                return _generic(f, booleans)
            dels = found
        else:
            adds.append(d)
    add_clauses = []
    for a in adds:
        c = literal_clause(a, booleans)
        if c is None:
            return _generic(f, booleans)
        add_clauses.append(c)
    if dels is None:
        dels = [(frozenset(), frozenset())]   # deleted unless an add condition holds
    return add_clauses, dels


def _generic(f: Formula, booleans: frozenset[str]) -> tuple[list[Literals], list[Literals]] | None:
    adds = _clauses(f, booleans)
    if adds is None:
        return None
    dels = _negated(adds)
    return None if dels is None else (adds, dels)


def literal_operators(action: Action, outcome: Outcome, env: Env, booleans: frozenset[str]
                      ) -> list[NamedOperator] | None:
    """The operators of ``action`` with ``outcome`` (one per clause), or None when not literal.

    ``env`` holds the static variables' values (substituted first); ``booleans`` are the
    Boolean variables that may still vary.
    """
    if reduce_formula(action.domain_guard, env) != TRUE:
        return None
    effect = _effect(outcome, env, booleans)
    if effect is None:
        return None
    add, delete, conditional = effect
    out: list[NamedOperator] = []
    for clause in action.precondition:
        pre = literal_clause(reduce_formula(clause.formula, env), booleans)
        if pre is None:
            return None
        if "<false>" in pre[1] or reduce_formula(clause.formula, env) == FALSE:
            continue
        op = _operator(pre, add, delete, conditional)
        if op is not None:
            out.append(op)
    return out


def _effect(outcome: Outcome, env: Env, booleans: frozenset[str]):
    """Unconditional adds and deletes and the conditional effects of one outcome (None: not literal)."""
    add: set[str] = set()
    delete: set[str] = set()
    conditional: list[tuple[Literals, str, bool]] = []
    for c in conjuncts(reduce_formula(outcome.formula, env)):
        if c == TRUE:
            continue
        if isinstance(c, Var) and c.primed and c.name in booleans:
            add.add(c.name)
        elif isinstance(c, Not) and isinstance(c.arg, Var) and c.arg.primed and c.arg.name in booleans:
            delete.add(c.arg.name)
        elif isinstance(c, Iff) and isinstance(c.left, Var) and c.left.primed and c.left.name in booleans:
            split = conditional_assignment(c.left.name, c.right, booleans)
            if split is None:
                return None
            adds, dels = split
            conditional += [(lits, c.left.name, True) for lits in adds]
            conditional += [(lits, c.left.name, False) for lits in dels]
        else:
            return None
    if add & delete or not {n for n in outcome.writes} >= add | delete:
        return None
    return add, delete, conditional


def _operator(pre: Literals, add: set[str], delete: set[str],
              conditional: list[tuple[Literals, str, bool]]) -> NamedOperator | None:
    """One operator: conditions implied by ``pre`` become unconditional, contradicted ones go."""
    pre_pos, pre_neg = pre
    add, delete = set(add), set(delete)
    effects: dict[Literals, tuple[set[str], set[str]]] = {}
    for (cpos, cneg), name, value in conditional:
        if cpos & pre_neg or cneg & pre_pos:
            continue
        cond = (cpos - pre_pos, cneg - pre_neg)
        if not cond[0] and not cond[1]:
            (add if value else delete).add(name)
            continue
        slot = effects.setdefault(cond, (set(), set()))
        slot[0 if value else 1].add(name)
    delete -= add
    always = frozenset(add)
    add -= pre_pos
    delete -= pre_neg
    named: list[NamedEffect] = []
    for (cpos, cneg), (eadd, edel) in effects.items():
        eadd = eadd - always
        edel = edel - always - (pre_neg | cneg)   # already false: a no-op (an add would win anyway)
        if eadd or edel:
            named.append((cpos, cneg, frozenset(eadd), frozenset(edel)))
    if not add and not delete and not named:
        return None
    return pre_pos, pre_neg, frozenset(add), frozenset(delete), tuple(named)

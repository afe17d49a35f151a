"""The policy judge's own relevance analysis: which atoms of a (partial) state are *live*.

Written on the model's formulas (``adlne.model``), independently of any solver. The analysis is
the delete relaxation of the all-outcomes reading: a *fact* is a variable with a value; from
the facts of a state, an action *fires* when some clause of the DNF of its ``PRE*`` has all its
facts reached, and then adds every fact one of its outcomes can write (``x'`` adds ``x = 1``,
``!x'`` adds ``x = 0``, ``x' <-> F`` adds ``x = 1`` where a clause of ``F`` is reached and ``x = 0``
where a clause of ``!F`` is); facts are never removed. An action *reads* the variables of its
``PRE*`` and of the right-hand sides of its outcomes. The *live* variables of a state are those
the ``Goal`` reads and those that some action firing from it reads.

Why a dead variable can never matter again (the argument the judge's abstraction rests on):

1. *Monotone*: more facts at the start fire more actions. The exploration of a state ``s`` only
   uses the start facts of its live variables (an action fires on facts it reads, and it is then
   live), so any ``t`` that agrees with ``s`` on ``live(s)`` fires at least the same actions:
   ``live(s) <= live(t)``.
2. *Dead stays dead*: every fact of a successor of ``s`` is reached from ``s`` (the action applies,
   so it fires, and its outcome's writes are among its adds), so the exploration of the successor
   is contained in that of ``s`` and ``live(s') <= live(s)``.
3. *Bisimulation*: if ``live(s) = live(t) = L`` and ``s``, ``t`` agree on ``L``, they have the same
   applicable actions (an applicable action fires, so its ``PRE*`` reads ``L`` only) and each
   outcome writes the same values (its right-hand sides read ``L`` only); the successors agree
   on ``L``, which contains both successors' live sets (2), so by (1) twice they have the same
   live set again, and the goal (live) holds in both or in neither.
4. *Rules*: a rule names a partial state. Started from the rule's facts only, the exploration
   gives the rule's own live set; a state ``t`` that matches the rule has those facts, so by (1)
   ``live(rule) <= live(t)``. A rule that names only atoms live in its own partial state
   (``Relevance.dead_in``: the judge refuses any other) therefore names only atoms live in every
   state it matches, and whether ``t`` matches it depends on ``t`` projected on ``live(t)``.

So the policy's action, the goal and the successors of a state depend only on the state
projected on its live atoms: the judge can explore those projections, one representative full
state each, instead of every full state. A model outside this reading (integer variables,
``ENV`` actions, ``Assume``/``Guarantee`` constraints, formulas that are not Boolean) gets
``exact = False``: every variable is live there (the abstraction is the identity).
"""

from __future__ import annotations

from typing import Mapping

from adlne.expr import And, BoolConst, Cmp, Const, Formula, Iff, Implies, Not, Or, Var, conjuncts, current_names
from adlne.model import Model

MAX_CLAUSES = 256


class _NotBoolean(Exception):
    """A formula outside the literal reading (internal)."""


def _dnf(f: Formula, positive: bool = True) -> list[frozenset[tuple[str, int]]]:
    """The DNF of ``f`` (``positive``) or of ``!f`` as clauses of (variable, value) facts; current state only."""
    if isinstance(f, BoolConst):
        return [frozenset()] if f.value == positive else []
    if isinstance(f, Var):
        if f.primed:
            raise _NotBoolean(f.name)
        return [frozenset({(f.name, 1 if positive else 0)})]
    if isinstance(f, Cmp) and f.op in ("=", "!=") and isinstance(f.left, Var) and isinstance(f.right, Const) \
            and f.right.value in (0, 1) and not f.left.primed:
        value = f.right.value if f.op == "=" else 1 - f.right.value
        return [frozenset({(f.left.name, value if positive else 1 - value)})]
    if isinstance(f, Not):
        return _dnf(f.arg, not positive)
    if isinstance(f, (And, Or)):
        if isinstance(f, And) == positive:                 # a conjunction: the product of the clauses
            out = [frozenset()]
            for a in f.args:
                out = _cap([c | d for c in out for d in _dnf(a, positive) if _consistent(c | d)])
            return out
        return _cap([c for a in f.args for c in _dnf(a, positive)])
    if isinstance(f, Implies):
        return _dnf(Or((Not(f.left), f.right)), positive)
    if isinstance(f, Iff):
        return _dnf(Or((And((f.left, f.right)), And((Not(f.left), Not(f.right))))), positive)
    raise _NotBoolean(type(f).__name__)


def _consistent(c: frozenset[tuple[str, int]]) -> bool:
    return len({n for n, _ in c}) == len(c)


def _cap(clauses: list[frozenset[tuple[str, int]]]) -> list[frozenset[tuple[str, int]]]:
    out = list(dict.fromkeys(clauses))
    if len(out) > MAX_CLAUSES:
        raise _NotBoolean(f"more than {MAX_CLAUSES} DNF clauses")
    return out


class Relevance:
    """The relaxed exploration of one model, compiled once: ``live(facts)`` for states and rules."""

    def __init__(self, model: Model):
        self.names = tuple(v.name for v in model.variables)
        self.index = {n: i for i, n in enumerate(self.names)}
        self.goal_reads = frozenset(current_names(model.goals[0].formula)) if model.goals else frozenset()
        self.exact = True
        self.why = ""
        try:
            self._compile(model)
        except _NotBoolean as exc:
            self.exact = False
            self.why = str(exc)

    def _compile(self, model: Model) -> None:
        if model.env_tags or model.assumptions or model.guarantees or any(not v.is_bool for v in model.variables):
            raise _NotBoolean("ENV actions, Assume/Guarantee constraints or integer variables")
        ix = self.index
        self.unit_need: list[int] = []
        self.unit_adds: list[tuple[int, ...]] = []
        self.unit_action: list[int] = []
        self.waiting: list[list[int]] = [[] for _ in range(2 * len(self.names))]
        self.free: list[int] = []
        self.reads: list[frozenset[str]] = []
        for k, a in enumerate(x for x in model.actions if x.is_sys):
            pre = _dnf(a.pre_star)
            reads = set(current_names(a.pre_star))
            plain: set[int] = set()
            cond: list[tuple[frozenset[tuple[str, int]], int]] = []
            for o in a.outcomes:
                defined = set()
                for part in conjuncts(o.formula):
                    name, adds = self._part(part, reads)
                    defined.add(name)
                    if adds is None:
                        plain.add(2 * ix[name[0]] + name[1])
                    else:
                        cond.extend(adds)
                if {n for n, _ in defined} != set(o.writes):
                    raise _NotBoolean(f"an outcome of {a.name} does not fix what it writes")
            self.reads.append(frozenset(reads))
            for c in pre:
                self._unit(c, tuple(sorted(plain)), k)
                for extra, fact in cond:
                    if _consistent(c | extra):
                        self._unit(c | extra, (fact,), k)

    def _part(self, part: Formula, reads: set[str]):
        """One conjunct of an outcome: ``((var, value), None)`` for a literal, or ``((var, -1), adds)``."""
        lit = _dnf_literal(part)
        if lit is not None:
            return lit, None
        if isinstance(part, Iff) and isinstance(part.left, Var) and part.left.primed:
            name, rhs = part.left.name, part.right
            reads.update(current_names(rhs))
            adds = [(c, 2 * self.index[name] + 1) for c in _dnf(rhs, True)]
            adds += [(c, 2 * self.index[name]) for c in _dnf(rhs, False)]
            return (name, -1), adds
        raise _NotBoolean("an outcome that is not a conjunction of next-state literals and x' <-> F")

    def _unit(self, clause: frozenset[tuple[str, int]], adds: tuple[int, ...], action: int) -> None:
        u = len(self.unit_need)
        facts = {2 * self.index[n] + x for n, x in clause}
        self.unit_need.append(len(facts))
        self.unit_adds.append(adds)
        self.unit_action.append(action)
        for f in facts:
            self.waiting[f].append(u)
        if not facts:
            self.free.append(u)

    def live(self, facts: Mapping[str, int]) -> frozenset[str]:
        """The live variables of the (partial) state ``facts``: the Goal's and those an action firing from it reads."""
        if not self.exact:
            return frozenset(self.names)
        ix = self.index
        reached = bytearray(2 * len(self.names))
        layer = []
        for n, x in facts.items():
            f = 2 * ix[n] + (1 if x else 0)
            reached[f] = 1
            layer.append(f)
        need = self.unit_need[:]
        fired_actions = set()
        pending = list(self.free)
        waiting, adds = self.waiting, self.unit_adds
        while layer or pending:
            for f in layer:
                for u in waiting[f]:
                    need[u] -= 1
                    if not need[u]:
                        pending.append(u)
            layer = []
            for u in pending:
                fired_actions.add(self.unit_action[u])
                for f in adds[u]:
                    if not reached[f]:
                        reached[f] = 1
                        layer.append(f)
            pending = []
        live = set(self.goal_reads)
        for k in fired_actions:
            live |= self.reads[k]
        return frozenset(live)

    def dead_in(self, facts: Mapping[str, int]) -> list[str]:
        """The variables ``facts`` names that are not live in it (in declaration order)."""
        live = self.live(facts)
        return [n for n in self.names if n in facts and n not in live]


def _dnf_literal(part: Formula) -> tuple[str, int] | None:
    """``x'`` / ``!x'`` / ``x' = 0|1``: (x, value); None otherwise."""
    if isinstance(part, Var) and part.primed:
        return part.name, 1
    if isinstance(part, Not) and isinstance(part.arg, Var) and part.arg.primed:
        return part.arg.name, 0
    if isinstance(part, Cmp) and part.op == "=" and isinstance(part.left, Var) and part.left.primed \
            and isinstance(part.right, Const) and part.right.value in (0, 1):
        return part.left.name, part.right.value
    return None

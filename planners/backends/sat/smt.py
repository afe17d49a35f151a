"""The lifted SMT encoding: the classical reading unrolled in z3 with bounded integers.

No grounding to atoms: every model variable written by a ``SYS`` action is one z3 integer (or
Boolean) per step, bounded by its domain; the others are constants (their initial value). Step
``t`` chooses exactly one action (a pseudo-Boolean constraint over one Boolean per action); the
chosen action's ``PRE*`` holds at ``t`` and its kept outcome relates ``t`` and ``t + 1`` as linear
arithmetic; a variable changes only if the chosen action writes it (explanatory frame axiom,
for a Boolean per direction: it becomes true only by an action that may set it true);
every ``Guarantee`` holds on the transition. An outcome that leaves some written
values free (``x' >= 8``) takes the smallest next state that keeps the guarantees, as the
reference semantics does. The horizon grows in the same solver with goal-activation
assumptions, as in the SAT encoding (bounded model checking, Biere et al. TACAS 1999).
Optionally, action landmarks (from the grounder, with pairwise disjoint action sets) are
counted under the goal assumption as in the SAT encoding: each occurs, and at most ``T - k``
steps are not the first occurrence of a landmark.
"""

from __future__ import annotations

import itertools
import time
from dataclasses import dataclass, field
from typing import Any, Mapping

import z3

from adlne.errors import BackendError, UnsupportedError
from adlne.expr import And, Arith, BoolConst, Cmp, Const, Formula, Iff, Implies, IntExpr, Not, Or, Var
from adlne.grounding.ground import assignment, sys_actions
from adlne.expr import conjuncts
from adlne.model import Action, Model, Outcome

_MAX_FREE_TUPLES = 4096


def _nary(make: Any, parts: list[Any], empty: bool) -> Any:
    if not parts:
        return z3.BoolVal(empty)
    if len(parts) == 1:
        return parts[0]
    ctx = parts[0].ctx
    arr = (z3.Ast * len(parts))(*[p.as_ast() for p in parts])
    return z3.BoolRef(make(ctx.ref(), len(parts), arr), ctx)


def _and(parts: list[Any]) -> Any:
    """``z3.And`` without the Python-side checks (they cost about a millisecond per call)."""
    return _nary(z3.Z3_mk_and, parts, True)


def _or(parts: list[Any]) -> Any:
    """``z3.Or`` without the Python-side checks."""
    return _nary(z3.Z3_mk_or, parts, False)


def _not(x: Any) -> Any:
    """``z3.Not`` without the Python-side checks."""
    return z3.BoolRef(z3.Z3_mk_not(x.ctx.ref(), x.as_ast()), x.ctx)


@dataclass(frozen=True)
class _Classical:
    label: str
    action: Action
    outcome: Outcome


def classical_actions(model: Model, determinisation: str) -> tuple[_Classical, ...]:
    """The kept (action, outcome) pairs with their plan names (``a`` or ``a#k``)."""
    out = []
    for a in sys_actions(model):
        if determinisation == "first":
            out.append(_Classical(a.name, a, a.outcomes[0]))
        else:
            out.extend(_Classical(f"{a.name}#{k}", a, o) for k, o in enumerate(a.outcomes, start=1))
    return tuple(out)


@dataclass
class SmtEncoding:
    """The incremental z3 formula of a model's classical reading up to the current horizon."""

    model: Model
    initial: Mapping[str, int]
    determinisation: str = "first"
    loopfree: bool = False
    landmarks: tuple[frozenset[str], ...] = ()
    earliest: Mapping[str, int] = field(default_factory=dict)
    horizon: int = 0
    seconds_encoding: float = 0.0
    seconds_solving: float = 0.0
    layers: list[dict[str, Any]] = field(default_factory=list)

    def __post_init__(self) -> None:
        start = time.perf_counter()
        self.actions = classical_actions(self.model, self.determinisation)
        self.dynamic = [v for v in self.model.variables
                        if any(v.name in a.writes for a in sys_actions(self.model))]
        names = {v.name for v in self.dynamic}
        self.static = {v.name: int(self.initial[v.name]) for v in self.model.variables if v.name not in names}
        self.solver = z3.SolverFor("QF_LIA")
        self.acts: list[list[Any]] = []
        self.parsed = [self._parse(ca) for ca in self.actions]
        self.writers = {v.name: [i for i, ca in enumerate(self.actions) if v.name in ca.outcome.writes]
                        for v in self.dynamic}
        # the constant a Boolean is assigned (x' = 1 or x' = 0), per action: the frame axiom
        # then says which actions can make it true and which can make it false
        self.may_set = [{w: e.value for w, e in assigned.items()
                         if isinstance(e, Const) and self.model.var[w].is_bool}
                        for assigned, _, _ in self.parsed]
        index = {ca.label: i for i, ca in enumerate(self.actions)}
        self.landmark_ids = [sorted(index[x] for x in labels if x in index) for labels in self.landmarks]
        self.occ: list[list[Any]] = [[z3.BoolVal(False)] for _ in self.landmarks]
        self.repeat: list[Any] = []
        self.goal_lits: dict[int, Any] = {}
        self.lam: Any = None
        self.n_vars = 0
        self._layer()
        for v in self.dynamic:
            self.solver.add(self._var(v.name, 0) == self._const(v.name, self.initial[v.name]))
        self.seconds_encoding += time.perf_counter() - start
        if self.loopfree:
            self.enable_loopfree()

    # --- translation -------------------------------------------------------------------------
    def _layer(self) -> None:
        t = len(self.layers)
        layer: dict[str, Any] = {}
        for v in self.dynamic:
            if v.is_bool:
                layer[v.name] = z3.Bool(f"{v.name}@{t}")
            else:
                x = z3.Int(f"{v.name}@{t}")
                layer[v.name] = x
                self.solver.add(x >= v.lo, x <= v.hi)
            self.n_vars += 1
        self.layers.append(layer)

    def _const(self, name: str, value: int) -> Any:
        return z3.BoolVal(bool(value)) if self.model.var[name].is_bool else z3.IntVal(value)

    def _var(self, name: str, t: int) -> Any:
        return self.layers[t][name]

    def _lookup(self, v: Var, t: int, override: Mapping[str, int] | None) -> tuple[Any, bool]:
        """z3 term of ``v`` at ``t`` (``t + 1`` when primed) and whether it is Boolean."""
        is_bool = self.model.var[v.name].is_bool
        if override is not None and v.primed and v.name in override:
            return self._const(v.name, override[v.name]), is_bool
        if v.name in self.static:
            return self._const(v.name, self.static[v.name]), is_bool
        return self._var(v.name, t + 1 if v.primed else t), is_bool

    def term(self, node: IntExpr, t: int, override: Mapping[str, int] | None = None) -> Any:
        """An integer expression at step ``t``."""
        if isinstance(node, Const):
            return z3.IntVal(node.value)
        if isinstance(node, BoolConst):
            return z3.IntVal(int(node.value))
        if isinstance(node, Var):
            x, is_bool = self._lookup(node, t, override)
            return z3.If(x, 1, 0) if is_bool else x
        if isinstance(node, Arith):
            left, right = self.term(node.left, t, override), self.term(node.right, t, override)
            return {"+": left + right, "-": left - right, "*": left * right}[node.op]
        raise BackendError(f"smt: not an integer expression: {node!r}")

    def formula(self, node: Formula, t: int, override: Mapping[str, int] | None = None) -> Any:
        """A formula over steps ``t`` and ``t + 1``."""
        if isinstance(node, BoolConst):
            return z3.BoolVal(node.value)
        if isinstance(node, Var):
            x, is_bool = self._lookup(node, t, override)
            return x if is_bool else x != 0
        if isinstance(node, Cmp):
            left, right = self.term(node.left, t, override), self.term(node.right, t, override)
            return {"=": left == right, "!=": left != right, "<": left < right, "<=": left <= right,
                    ">": left > right, ">=": left >= right}[node.op]
        if isinstance(node, Not):
            return _not(self.formula(node.arg, t, override))
        if isinstance(node, And):
            return _and([self.formula(a, t, override) for a in node.args])
        if isinstance(node, Or):
            return _or([self.formula(a, t, override) for a in node.args])
        if isinstance(node, Implies):
            return z3.Implies(self.formula(node.left, t, override), self.formula(node.right, t, override))
        if isinstance(node, Iff):
            return self.formula(node.left, t, override) == self.formula(node.right, t, override)
        raise BackendError(f"smt: not a formula: {node!r}")

    def _equal(self, name: str, t: int, value: Any) -> Any:
        x = self._var(name, t + 1)
        if self.model.var[name].is_bool:
            return x == (value != 0)
        return x == value

    def _parse(self, ca: _Classical) -> tuple[dict[str, IntExpr], list[Formula], list[str]]:
        """An outcome's assignments ``x' = e``, its other conjuncts, and its free written names."""
        o = ca.outcome
        assigned: dict[str, IntExpr] = {}
        constraints: list[Formula] = []
        for c in conjuncts(o.formula):
            target = assignment(c, o.writes)
            if target is not None and target[0] not in assigned:
                assigned[target[0]] = target[1]
            else:
                constraints.append(c)
        order = {v.name: i for i, v in enumerate(self.model.variables)}
        free = sorted((w for w in o.writes if w not in assigned), key=order.__getitem__)
        return assigned, constraints, free

    def _transition(self, i: int, t: int) -> Any:
        """``PRE*`` and the kept outcome of classical action ``i`` from ``t`` to ``t + 1``.

        The frame is the explanatory frame axiom of ``extend``; the guarantees hold at every step,
        and are part of the choice of the smallest next state when the outcome leaves values free.
        """
        ca = self.actions[i]
        assigned, constraints, free = self.parsed[i]
        parts = [self.formula(ca.action.pre_star, t)]
        for name, e in assigned.items():
            var = self.model.var[name]
            x = self._var(name, t + 1)
            if isinstance(e, Const):
                if not var.lo <= e.value <= var.hi:
                    return z3.BoolVal(False)
                parts.append((x if e.value else _not(x)) if var.is_bool else x == e.value)
                continue
            value = self.term(e, t)
            parts += [value >= var.lo, value <= var.hi, self._equal(name, t, value)]
        if not free:
            parts += [self.formula(f, t) for f in constraints]
            return _and(parts)
        checks = constraints + [g.formula for g in self.model.guarantees]
        domains = [self.model.var[w].domain for w in free]
        size = 1
        for d in domains:
            size *= len(d)
        if size > _MAX_FREE_TUPLES:
            raise UnsupportedError(f"smt: action {ca.action.name} leaves {len(free)} next values free "
                                   f"over {size} combinations (at most {_MAX_FREE_TUPLES})")
        options = []
        earlier: list[Any] = []
        for values in itertools.product(*domains):
            env = dict(zip(free, values))
            holds_here = z3.And(*[self.formula(f, t, env) for f in checks]) if checks else z3.BoolVal(True)
            pick = z3.And(*[self._equal(w, t, z3.IntVal(k)) for w, k in env.items()])
            options.append(z3.And(pick, holds_here, *[z3.Not(e) for e in earlier]))
            earlier.append(holds_here)
        parts.append(z3.Or(*options))
        return z3.And(*parts)

    # --- the incremental interface of the horizon loop ----------------------------------------
    def extend(self) -> None:
        """Add the transition from the current horizon ``t`` to ``t + 1``."""
        start = time.perf_counter()
        t = self.horizon
        self._layer()
        row = [z3.Bool(f"do@{t}:{ca.label}") for ca in self.actions]
        self.n_vars += len(row)
        self.acts.append(row)
        add = self.solver.add
        add(z3.PbEq([(x, 1) for x in row], 1) if row else z3.BoolVal(False))
        for i, x in enumerate(row):
            if self.earliest.get(self.actions[i].label, 0) > t:
                add(_not(x))
            else:
                add(z3.Implies(x, self._transition(i, t)))
        for v in self.dynamic:
            now, nxt = self._var(v.name, t), self._var(v.name, t + 1)
            if v.is_bool:
                up = [row[i] for i in self.writers[v.name] if self.may_set[i].get(v.name, 1) == 1]
                down = [row[i] for i in self.writers[v.name] if self.may_set[i].get(v.name, 0) == 0]
                add(_or([now, _not(nxt), *up]))
                add(_or([_not(now), nxt, *down]))
            else:
                add(_or([nxt == now, *[row[i] for i in self.writers[v.name]]]))
        for g in self.model.guarantees:
            add(self.formula(g.formula, t))
        if self.landmarks:
            rep = z3.Bool(f"repeat@{t}")
            self.repeat.append(rep)
            union = [row[i] for ids in self.landmark_ids for i in ids]
            add(_or([rep, *union]))
            for k, ids in enumerate(self.landmark_ids):
                before, after = self.occ[k][t], z3.Bool(f"occ{k}@{t + 1}")
                self.occ[k].append(after)
                here = [row[i] for i in ids]
                add(after == _or([before, *here]))
                add(_or([_not(before), _not(_or(here)), rep]) if here else z3.BoolVal(True))
        self.horizon = t + 1
        if self.lam is not None:
            self._distinct_from_earlier(t + 1)
        self.seconds_encoding += time.perf_counter() - start

    def enable_loopfree(self) -> None:
        """Add the loop-free path constraints (under ``λ``) for every step so far and to come."""
        if self.lam is None:
            self.lam = z3.Bool("loopfree")
            for t in range(1, self.horizon + 1):
                self._distinct_from_earlier(t)

    def _distinct_from_earlier(self, t: int) -> None:
        for i in range(t):
            diff = [self._var(v.name, i) != self._var(v.name, t) for v in self.dynamic]
            self.solver.add(z3.Implies(self.lam, z3.Or(*diff) if diff else z3.BoolVal(False)))

    def goal_literal(self, horizon: int) -> Any:
        """The assumption that activates the goal at ``horizon``."""
        if horizon not in self.goal_lits:
            start = time.perf_counter()
            g = z3.Bool(f"goal@{horizon}")
            self.goal_lits[horizon] = g
            self.solver.add(z3.Implies(g, self.formula(self.model.goals[0].formula, horizon)))
            if self.landmarks:
                slack = horizon - len(self.landmarks)
                cond = [o[horizon] for o in self.occ]
                if slack < 0:
                    cond = [z3.BoolVal(False)]
                elif slack < len(self.repeat):
                    cond.append(z3.AtMost(*self.repeat, slack) if self.repeat else z3.BoolVal(True))
                self.solver.add(z3.Implies(g, z3.And(*cond)))
            self.seconds_encoding += time.perf_counter() - start
        return self.goal_lits[horizon]

    def refute(self, horizon: int) -> None:
        """Record that the goal is unreachable at ``horizon``."""
        g = self.goal_lits.get(horizon)
        if g is not None:
            self.solver.add(z3.Not(g))

    def solve(self, assumptions: list[Any], deadline: float | None) -> bool | None:
        """Satisfiable, unsatisfiable, or None when the deadline passed first."""
        start = time.perf_counter()
        try:
            if deadline is not None:
                left = deadline - start
                if left <= 0:
                    return None
                self.solver.set("timeout", max(1, int(left * 1000)))
            r = self.solver.check(*assumptions)
            if r == z3.sat:
                return True
            if r == z3.unsat:
                return False
            if deadline is not None and time.perf_counter() >= deadline - 0.05:
                return None
            raise BackendError(f"z3 gave up: {self.solver.reason_unknown()}")
        finally:
            self.seconds_solving += time.perf_counter() - start

    def plan_actions(self) -> list[str]:
        """The action names of the last model, step by step."""
        m = self.solver.model()
        out = []
        for row in self.acts:
            chosen = [i for i, x in enumerate(row) if z3.is_true(m.eval(x, model_completion=True))]
            out.append(self.actions[chosen[0]].label)
        return out

    def size(self) -> tuple[int, int]:
        """Declared variables and assertions of the formula."""
        return self.n_vars, len(self.solver.assertions())

    def close(self) -> None:
        """Nothing to free (z3 objects are garbage-collected)."""


"""The lifted SMT encoding: the classical reading unrolled in z3 with bounded integers.

No grounding to atoms: every model variable written by a ``SYS`` action is one z3 integer (or
Boolean) per step, bounded by its domain; the others are constants (their initial value). Step
``t`` chooses one action ``act_t``; the chosen action's ``PRE*`` holds at ``t``, its kept outcome
relates ``t`` and ``t + 1`` as linear arithmetic, every variable it does not write keeps its
value, and every ``Guarantee`` holds on the transition. An outcome that leaves some written
values free (``x' >= 8``) takes the smallest next state that keeps the guarantees, as the
reference semantics does. The horizon grows in the same solver with goal-activation
assumptions, as in the SAT encoding (bounded model checking, Biere et al. TACAS 1999).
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
from adlne.grounding.simplify import conjuncts
from adlne.model import Action, Model, Outcome

_MAX_FREE_TUPLES = 4096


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
        self.acts: list[Any] = []
        self.goal_lits: dict[int, Any] = {}
        self.lam = z3.Bool("loopfree") if self.loopfree else None
        self.n_vars = 0
        self._layer()
        for v in self.dynamic:
            self.solver.add(self._var(v.name, 0) == self._const(v.name, self.initial[v.name]))
        self.seconds_encoding += time.perf_counter() - start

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
            return z3.Not(self.formula(node.arg, t, override))
        if isinstance(node, And):
            return z3.And(*[self.formula(a, t, override) for a in node.args]) if node.args else z3.BoolVal(True)
        if isinstance(node, Or):
            return z3.Or(*[self.formula(a, t, override) for a in node.args]) if node.args else z3.BoolVal(False)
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

    def _transition(self, ca: _Classical, t: int) -> Any:
        """``PRE*``, outcome, frame and guarantees of one classical action from ``t`` to ``t + 1``."""
        o = ca.outcome
        parts = [self.formula(ca.action.pre_star, t)]
        assigned: dict[str, IntExpr] = {}
        constraints: list[Formula] = []
        for c in conjuncts(o.formula):
            target = assignment(c, o.writes)
            if target is not None and target[0] not in assigned and target[0] not in self.static:
                assigned[target[0]] = target[1]
            else:
                constraints.append(c)
        for v in self.dynamic:
            if v.name not in o.writes:
                parts.append(self._var(v.name, t + 1) == self._var(v.name, t))
        for name, e in assigned.items():
            value = self.term(e, t)
            var = self.model.var[name]
            parts += [value >= var.lo, value <= var.hi, self._equal(name, t, value)]
        checks = constraints + [g.formula for g in self.model.guarantees]
        order = {v.name: i for i, v in enumerate(self.model.variables)}
        free = sorted((w for w in o.writes if w not in assigned and w not in self.static), key=order.__getitem__)
        if not free:
            parts += [self.formula(f, t) for f in checks]
            return z3.And(*parts)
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
        act = z3.Int(f"act@{t}")
        self.n_vars += 1
        self.acts.append(act)
        self.solver.add(act >= 0, act < len(self.actions))
        for i, ca in enumerate(self.actions):
            self.solver.add(z3.Implies(act == i, self._transition(ca, t)))
        if self.lam is not None:
            for i in range(t + 1):
                diff = [self._var(v.name, i) != self._var(v.name, t + 1) for v in self.dynamic]
                self.solver.add(z3.Implies(self.lam, z3.Or(*diff) if diff else z3.BoolVal(False)))
        self.horizon = t + 1
        self.seconds_encoding += time.perf_counter() - start

    def goal_literal(self, horizon: int) -> Any:
        """The assumption that activates the goal at ``horizon``."""
        if horizon not in self.goal_lits:
            g = z3.Bool(f"goal@{horizon}")
            self.goal_lits[horizon] = g
            self.solver.add(z3.Implies(g, self.formula(self.model.goals[0].formula, horizon)))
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
        return [self.actions[m.eval(a, model_completion=True).as_long()].label for a in self.acts]

    def size(self) -> tuple[int, int]:
        """Declared variables and assertions of the formula."""
        return self.n_vars, len(self.solver.assertions())

    def close(self) -> None:
        """Nothing to free (z3 objects are garbage-collected)."""


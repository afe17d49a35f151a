"""Loading ADLnE: the AST of ``adlne.parse`` to the grounded ``Model`` (spec sections 1-5, 8, 9).

Constants (with ``-D`` overrides), arrays, quantifiers and ``s.t.`` parameters are expanded;
actions are numbered per tag in written order; effects get their primes by the left-side rule;
a ``SYS`` tag with one always-enabled action becomes a guarantee (law 3, settled reading 1);
``PRE*`` domain guards are computed (settled reading 2). Every error found is collected into
one ``LoadError``.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Mapping

from . import parse
from . import syntax as ast
from .check import outcome_guard, satisfying_state
from .errors import LoadError
from .limits import Deadline, LimitLike
from .expr import TRUE, Const, Formula, IntExpr, Var, conj, disj
from .model import (Action, Agent, Clause, Condition, Constraint, Model, Outcome, Penalty, Pos,
                    Variable, VarKind, is_sys_tag)
from .resolve import Abort, Array, Ctx, Reporter, Resolver, Scope, ast_names, element_name, splice
from .resolve import has_prime as ast_has_prime

_TAG = re.compile(r"^(SYS|ENV)(_[1-9][0-9]*)?$")


def load_file(path: str | Path, defines: Mapping[str, int] | None = None,
              deadline: LimitLike = None) -> Model:
    """Load an ``.adl`` file; ``defines`` override its ``const``s (``-D NAME=INT``).

    ``deadline`` (the command's one limit) is checked while the file is grounded; past it,
    ``TimeLimitExceeded`` is raised.
    """
    try:
        text = Path(path).read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError) as e:
        raise LoadError.at(Pos(str(path), 0, 0), f"cannot read the file: {e}") from None
    return load_text(text, str(path), defines or {}, deadline)


def load_text(text: str, file: str = "<text>", defines: Mapping[str, int] | None = None,
              deadline: LimitLike = None) -> Model:
    """Load ADLnE source text (``file`` names it in diagnostics)."""
    limit = Deadline.of(deadline)
    limit.progress("loading: parsing")
    doc = parse.parse_text(text, file, limit)
    return _Loader(doc, dict(defines or {}), limit).model()


@dataclass(frozen=True)
class _Grounded:
    """A grounded action before law 3 and numbering."""

    name: str
    tag: str
    schema: str
    params: tuple[tuple[str, int], ...]
    precondition: tuple[Clause, ...]
    outcomes: tuple[Outcome, ...]
    cost: IntExpr
    pos: Pos
    write_pos: dict[str, Pos] = field(default_factory=dict)
    fair: bool = False

    @property
    def always_enabled(self) -> bool:
        return disj(*(c.formula for c in self.precondition)) == TRUE


class _Loader:
    """One load: declarations first, then statements in written order."""

    def __init__(self, doc: ast.Document, defines: dict[str, int], deadline: Deadline):
        self.doc = doc
        self.defines = defines
        self.deadline = deadline
        self.report = Reporter(doc)
        self.consts: dict[str, int] = {}
        self.const_pos: dict[str, Pos] = {}
        self.variables: dict[str, Variable] = {}
        self.arrays: dict[str, Array] = {}
        self.declared: dict[str, Pos] = {}
        var_names = frozenset(s.name for s in doc.statements if isinstance(s, ast.VarDecl))
        self.res = Resolver(Scope(self.consts, self.variables, self.arrays, var_names), self.report,
                            deadline)

    # --- the whole file --------------------------------------------------------------------
    def model(self) -> Model:
        stmts = self.doc.statements
        domain = None
        for s in stmts:
            if isinstance(s, ast.DomainDecl):
                if domain is not None:
                    self.report.error(s.pos, "a second domain line", "one 'domain NAME' per file")
                domain = domain or s.name
        for s in stmts:
            if isinstance(s, ast.ConstDecl):
                self._guard(self._const, s)
        for name in sorted(set(self.defines) - set(self.consts)):
            known = ", ".join(self.consts) or "none"
            self.report.error(Pos(self.doc.file, 0, 0), f"-D {name}={self.defines[name]}: the file "
                              f"has no constant {name}", f"one of its constants ({known})")
        for s in stmts:
            if isinstance(s, ast.VarDecl):
                self._guard(self._var, s)
        self.actions: list[_Grounded] = []
        self.init: list[tuple[Formula, Pos]] = []
        self.goals: list[Condition] = []
        self.fairness: list[Condition] = []
        self.guarantees: list[Constraint] = []
        self.assumptions: list[Constraint] = []
        self.penalties: list[Penalty] = []
        self.agents: list[Agent] = []
        handlers = {ast.AgentDecl: self._agent, ast.InitStmt: self._init, ast.ActionStmt: self._action,
                    ast.CondStmt: self._cond, ast.PenaltyStmt: self._penalty}
        for s in stmts:
            handler = handlers.get(type(s))
            if handler is not None:
                self._guard(handler, s)
        actions = self._finish_actions()
        unsatisfiable = []
        for g in self.goals:
            self.deadline.progress("loading: checking the Goals")
            if satisfying_state(g.formula, self.variables, self.deadline) is None:
                unsatisfiable.append(g.pos)
                self.report.add("warning", g.pos, "no state satisfies this Goal: the problem has "
                                "no plan and no strategy", "a satisfiable Goal")
        errors = [d for d in self.report.diagnostics if d.severity == "error"]
        if errors:
            raise LoadError(sorted(errors, key=lambda d: (d.pos.line, d.pos.col)))
        return Model(
            domain=domain or _default_domain(self.doc.file),
            variables=tuple(self.variables.values()),
            actions=tuple(actions),
            init=conj(*(f for f, _ in self.init)),
            goals=tuple(self.goals),
            fairness=tuple(self.fairness),
            guarantees=tuple(self.guarantees),
            assumptions=tuple(self.assumptions),
            penalties=tuple(self.penalties),
            agents=tuple(self.agents),
            constants=tuple(self.consts.items()),
            file=self.doc.file,
            init_pos=self.init[0][1] if self.init else Pos(self.doc.file, 0, 0),
            unsatisfiable_goals=tuple(unsatisfiable),
            warnings=tuple(d for d in self.report.diagnostics if d.severity == "warning"),
        )

    def _guard(self, fn, stmt) -> None:
        self.deadline.progress("loading: grounding")
        try:
            fn(stmt)
        except Abort:
            pass

    def _declare(self, name: str, pos: Pos, what: str) -> None:
        if name in self.declared:
            first = self.declared[name]
            raise self.report.error(pos, f"duplicate name {name} (first declared at line "
                                    f"{first.line}, column {first.col})", f"a new name for this {what}")
        self.declared[name] = pos

    # --- declarations ----------------------------------------------------------------------
    def _const(self, s: ast.ConstDecl) -> None:
        self._declare(s.name, s.name_pos, "constant")
        value = self.res.const_int(s.value, Ctx("const"))
        self.consts[s.name] = self.defines.get(s.name, value)
        self.const_pos[s.name] = s.name_pos

    def _range(self, r: ast.RangeE, what: str) -> tuple[int, int]:
        lo, hi = self.res.const_int(r.lo, Ctx("const")), self.res.const_int(r.hi, Ctx("const"))
        if lo > hi:
            raise self.report.error(r.pos, f"empty domain {lo}..{hi} for {what}",
                                    "LO..HI with LO <= HI")
        return lo, hi

    def _var(self, s: ast.VarDecl) -> None:
        self._declare(s.name, s.name_pos, "variable")
        dims = tuple(self._range(d, f"the index of {s.name}") for d in s.dims)
        lo, hi = (0, 1) if s.type is None else self._range(s.type, s.name)
        kind = VarKind.INPUT if s.kind == "input" else VarKind.STATE
        ranges = [range(a, b + 1) for a, b in dims]
        names: dict[tuple[int, ...], str] = {}
        for index in _product(ranges):
            name = names[index] = element_name(s.name, index)
            self.variables[name] = Variable(name, lo, hi, s.type is None, kind, s.name_pos)
        if dims:
            self.arrays[s.name] = Array(s.name, dims, s.name_pos, names)

    def _agent(self, s: ast.AgentDecl) -> None:
        params = frozenset(r.name for i in s.indices for r in ast_names(i) if r.name not in self.consts)
        for env in self._envs(s.st, Ctx("const", params=params)):
            ctx = Ctx("current", "an agent declaration", env, params=params)
            index = tuple(self.res.const_int(i, replace(ctx, in_index=True)) for i in s.indices)
            name = element_name(s.name, index)
            xy = [self.res.int(r, ctx) for r in (s.x, s.y)]
            if not all(isinstance(v, Var) for v in xy):
                raise self.report.error(s.pos, "an agent's position is two variables",
                                        "agent NAME = (XVAR, YVAR)")
            self.agents.append(Agent(name, xy[0].name, xy[1].name, s.pos))  # type: ignore[union-attr]

    def _envs(self, st: ast.SuchThat | None, ctx: Ctx) -> list[dict[str, int]]:
        return self.res.bindings(st.items, ctx) if st is not None else [{}]

    # --- statements ------------------------------------------------------------------------
    def _dnf(self, cl: ast.ClauseList, ctx: Ctx) -> list[tuple[Formula, Pos]]:
        if cl.constant is not None:
            return [(TRUE if cl.constant else disj(), cl.pos)]
        return [(self.res.clause(c, ctx), c.pos) for c in cl.clauses]

    def _safety(self, cl: ast.ClauseList, ctx: Ctx, writes: dict[str, Pos] | None = None
                ) -> list[tuple[Formula, Pos, frozenset[str]]]:
        """Effect-like clauses: literal when primed, else the left-side rule (spec section 5)."""
        if cl.constant is not None:
            return [(TRUE if cl.constant else disj(), cl.pos, frozenset())]
        out = []
        for c in cl.clauses:
            w: dict[str, Pos] = {}
            mode = "literal" if ast_has_prime(c) else "leftside"
            f = self.res.clause(c, replace(ctx, mode=mode, writes=w))
            if writes is not None and not writes:
                writes.update(w)
            elif writes is not None:
                for name, pos in w.items():
                    writes.setdefault(name, pos)
            out.append((f, c.pos, frozenset(w)))
        return out

    def _init(self, s: ast.InitStmt) -> None:
        clauses = self._dnf(s.clauses, Ctx("current", "Init"))
        self.init.append((disj(*(f for f, _ in clauses)), s.pos))

    def _cond(self, s: ast.CondStmt) -> None:
        where = {"goal": "a Goal", "fairness": "a Fairness"}.get(s.kind, "")
        for env in self._envs(s.st, Ctx("const")):
            if s.kind in ("goal", "fairness"):
                f = disj(*(f for f, _ in self._dnf(s.clauses, Ctx("current", where, env))))
                (self.goals if s.kind == "goal" else self.fairness).append(Condition(f, s.pos))
            else:
                parts = self._safety(s.clauses, Ctx("leftside", env=env))
                origin = "Guarantee" if s.kind == "guarantee" else "Assume"
                target = self.guarantees if s.kind == "guarantee" else self.assumptions
                target.append(Constraint(disj(*(f for f, _, _ in parts)), origin, s.pos))

    def _penalty(self, s: ast.PenaltyStmt) -> None:
        for env in self._envs(s.st, Ctx("const")):
            ctx = Ctx("current", "a Penalty", env)
            weight = self.res.const_int(s.weight, ctx)
            f = disj(*(f for f, _ in self._dnf(s.clauses, ctx)))
            self.penalties.append(Penalty(weight, f, s.pos))

    def _action(self, s: ast.ActionStmt) -> None:
        tag = (s.tag or "SYS").upper()
        if not _TAG.match(tag):
            raise self.report.error(s.tag_pos or s.pos, f"unknown tag {s.tag}",
                                    "SYS, SYS_k, ENV or ENV_k (k = 1, 2, ...)")
        sections: dict[str, ast.Section] = {}
        for sec in s.sections:
            if sec.kind in sections:
                raise self.report.error(sec.pos, f"a second {sec.kind.upper()} in action {s.name}",
                                        f"one {sec.kind.upper()} section")
            sections[sec.kind] = sec
        for need in ("precond", "effect"):
            if need not in sections:
                raise self.report.error(s.pos, f"action {s.name} has no {need.upper()}",
                                        f"'{need.upper()}: {{...}}'")
        name_params = frozenset(r.name for i in s.indices for r in ast_names(i)
                                if r.name not in self.consts)
        base = Ctx("const", params=name_params)
        envs = self._envs(s.st, base)
        schema = s.name + "".join(f"[{_text(i)}]" for i in s.indices)
        for k, env in enumerate(envs):
            if k % 256 == 255:
                self.deadline.progress("loading: grounding actions", k, len(envs))
            ctx = base.bind(env)
            index = tuple(self.res.const_int(i, replace(ctx, in_index=True)) for i in s.indices)
            name = element_name(s.name, index)
            if not s.indices and env:  # the thesis's `surveyX`, else NAME[v1][v2]...
                name = next(iter(splice(s.name, env)), element_name(s.name, tuple(env.values())))
            pre = sections["precond"].value
            assert isinstance(pre, ast.ClauseList)
            clauses = tuple(Clause(f, p) for f, p in
                            self._dnf(pre, replace(ctx, mode="current", where="a precondition")))
            writes: dict[str, Pos] = {}
            eff = sections["effect"].value
            assert isinstance(eff, ast.ClauseList)
            outcomes = tuple(Outcome(f, w, p) for f, p, w in
                             self._safety(eff, replace(ctx, mode="leftside"), writes))
            cost: IntExpr = Const(1)
            if "cost" in sections:
                cost_e = sections["cost"].value
                cost = self.res.int(cost_e, replace(ctx, mode="current", where="COST"))  # type: ignore[arg-type]
            params = tuple(env.items())
            fair = self._fair(sections["effect"], tag, name, len(outcomes))
            self.actions.append(_Grounded(name, tag, schema, params, clauses, outcomes, cost,
                                          s.pos, writes, fair))

    def _fair(self, effect: ast.Section, tag: str, name: str, outcomes: int) -> bool:
        """``EFFECT: fair``: an error on an ENV action, a warning (and no mark) on one outcome (docs/fair.md)."""
        if not effect.fair:
            return False
        if not is_sys_tag(tag):
            raise self.report.error(effect.pos, f"{tag} action {name} has fair outcomes: the "
                                    "environment's own choices stay adversarial",
                                    "'fair' only on the EFFECT of a SYS action")
        if outcomes < 2:
            self.report.add("warning", effect.pos, f"'fair' on the deterministic effect of {name} "
                            "has no meaning and is ignored", "'fair' on an EFFECT with two or more outcomes")
            return False
        return True

    # --- actions: law 3, numbering, writers, PRE* ------------------------------------------
    def _finish_actions(self) -> list[Action]:
        seen: dict[str, _Grounded] = {}
        for g in self.actions:
            if g.name in seen:
                first = seen[g.name].pos
                self.report.error(g.pos, f"duplicate action name {g.name} (first at line "
                                  f"{first.line}, column {first.col})", "a new action name")
            seen.setdefault(g.name, g)
        by_tag: dict[str, list[_Grounded]] = {}
        for g in self.actions:
            by_tag.setdefault(g.tag, []).append(g)
        kept: list[_Grounded] = []
        for tag, group in by_tag.items():
            if is_sys_tag(tag) and len(group) == 1 and group[0].always_enabled and not group[0].fair:
                g = group[0]
                self.guarantees.append(Constraint(disj(*(o.formula for o in g.outcomes)),
                                                  f"Action {g.name} ({tag}, law 3)", g.pos))
            else:
                kept.extend(group)
        writer: dict[str, tuple[str, Pos]] = {}
        inputs = {n for n, v in self.variables.items() if v.kind is VarKind.INPUT}
        for g in kept:
            sys_inputs = inputs if is_sys_tag(g.tag) else ()
            for var, pos in g.write_pos.items():
                if var in sys_inputs:
                    self.report.error(pos, f"{g.tag} action {g.name} writes input {var}",
                                      "an input to be set only by ENV actions or Assume")
                first = writer.get(var)
                if first is None:
                    writer[var] = (g.tag, pos)
                elif first[0] != g.tag:
                    t, p = first
                    self.report.error(pos, f"{var} is written by two tags: {g.tag} here and {t} "
                                      f"(at line {p.line}, column {p.col})", "one tag per variable")
        numbers: dict[str, int] = {}
        out = []
        for g in kept:
            numbers[g.tag] = numbers.get(g.tag, 0) + 1
            out.append(Action(g.name, g.tag, numbers[g.tag], g.precondition, g.outcomes, g.cost,
                              self._domain_guard(g.outcomes), g.schema, g.params, g.pos, fair=g.fair))
        return out

    def _domain_guard(self, outcomes: tuple[Outcome, ...]) -> Formula:
        """``PRE*``'s guard: every assignment ``x' = e`` of every outcome keeps ``e`` in x's domain."""
        guards: list[Formula] = []
        for o in outcomes:
            guards.extend(g for g in outcome_guard(o.formula, self.variables) if g not in guards)
        return conj(*guards)


def _product(ranges: list[range]):
    if not ranges:
        yield ()
        return
    for v in ranges[0]:
        for rest in _product(ranges[1:]):
            yield (v,) + rest


def _text(e: ast.Expr) -> str:
    if isinstance(e, ast.Ref):
        return e.name + "".join(f"[{_text(i)}]" for i in e.indices)
    if isinstance(e, ast.Num):
        return str(e.value)
    if isinstance(e, ast.Bin):
        return f"{_text(e.left)}{e.op}{_text(e.right)}"
    if isinstance(e, ast.Neg):
        return "-" + _text(e.arg)
    if isinstance(e, ast.Group):
        return "(" + ", ".join(_text(i) for i in e.items) + ")"
    return "?"


def _default_domain(file: str) -> str:
    stem = Path(file).stem
    return stem if stem and not stem.startswith("<") else "unnamed"


__all__ = ["load_file", "load_text"]

"""The classical reading (spec section 7, docs/architecture.md reading 5) grounded to a ``GroundTask``.

Each ``SYS`` action, per precondition clause and per kept outcome, gives one transition formula
over ``(s, s')``: the clause and ``PRE*`` guard, the outcome, the frame (every variable the
outcome does not write is unchanged), the domains of the written values, and every
``Guarantee``. Variables no ``SYS`` action writes are static: both their current and next values
are their initial value. The frame, the assignments ``x' = e`` and the statics are substituted
into the formula, which is then split (Shannon expansion) on one variable at a time until

* every written value, the cost and the penalties are constants, and
* what remains is a conjunction of single-variable conditions, which become precondition atoms
  (``x=k`` for one allowed value, else the negated atoms of the excluded values).

So a guarantee is compiled into the operators: an operator exists only where, for every state
meeting its preconditions, its transition keeps every guarantee; a transition that would break
one has no operator (Rintanen's compilation of state constraints into operators). Operators
that change nothing are dropped, and relaxed reachability from the initial state (``relaxed``)
keeps only reachable operators and integer values. A goal that is not a conjunction of
single-variable conditions gets a derived atom ``<goal>`` that each operator writing one of its
variables sets to the goal's value in the state entered.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field, replace
from functools import cached_property
from typing import Any, Iterator, Mapping

from ..errors import OptionError, TooLargeError, UnsupportedError
from ..expr import FALSE, TRUE, Cmp, Const, Formula, IntExpr, Not, Var, conj, has_prime, prime
from ..limits import Deadline
from ..model import Action, Model, Outcome, is_sys_tag
from .initial import classical_initial
from .literal import literal_operators
from .relaxed import relaxed_reachable
from .relevance import relevant
from .show import format_task  # noqa: F401  (``planners show --grounded`` imports it from here)
from ..expr import conjuncts
from .simplify import keys, reduce_formula, reduce_int
from .state import GOAL_ATOM
from .task import CondEffect, GroundOperator, GroundTask

log = logging.getLogger(__name__)

DETERMINISATIONS = ("first", "all", "all-outcomes")
Key = tuple[str, bool]


def int_atom(name: str, value: int) -> str:
    """The atom name of integer variable ``name`` having ``value``."""
    return f"{name}={value}"


@dataclass
class _Node:
    """A partial grounding: the values chosen so far and what still depends on the rest."""

    rho: dict[Key, int]
    allowed: dict[Key, frozenset[int]]
    multi: list[Formula]
    effects: dict[str, IntExpr]
    cost: IntExpr
    penalties: list[tuple[int, Formula]]
    goal: Formula | None


class _StepEnv:
    """What an outcome's step substitutes, looked up without a dict of every variable per action:
    an assignment ``w' = e`` of the outcome, else ``w' = w`` for a dynamic variable it does not
    write (the frame), else a static variable's one value (``Mapping.get`` is all
    ``simplify`` asks of it)."""

    __slots__ = ("static", "assigned", "dynamic", "writes")

    def __init__(self, static: Mapping[Key, int], assigned: Mapping[str, IntExpr],
                 dynamic: frozenset[str], writes: frozenset[str]):
        self.static, self.assigned, self.dynamic, self.writes = static, assigned, dynamic, writes

    def get(self, key: Key, default: Any = None) -> Any:
        name, primed = key
        if primed:
            e = self.assigned.get(name)
            if e is not None:
                return e
            if name in self.dynamic and name not in self.writes:
                return Var(name)
        return self.static.get(key, default)


@dataclass
class _Builder:
    """Grounds the actions of one model; operators refer to atoms by name until the end."""

    model: Model
    dynamic: frozenset[str]
    static_env: dict[Key, int]
    guarantees: tuple[Formula, ...]
    penalties: tuple[tuple[int, Formula], ...]
    goal_multi: Formula | None
    costs: bool
    ops: list[tuple[str, str, frozenset[str], frozenset[str], frozenset[str], frozenset[str], int]] = \
        field(default_factory=list)
    noops: int = 0

    @cached_property
    def order(self) -> dict[str, int]:
        """Each variable's place in declaration order (made once: was once per action)."""
        return {v.name: i for i, v in enumerate(self.model.variables)}

    def domain(self, key: Key) -> frozenset[int]:
        return frozenset(self.model.var[key[0]].domain)

    # --- one action, clause and outcome ----------------------------------------------------
    def ground(self, label: str, action: Action, outcome: Outcome, clause_no: int, clause: Formula,
               several_clauses: bool) -> None:
        assigned: dict[str, IntExpr] = {}
        constraints: list[Formula] = []
        for c in conjuncts(outcome.formula):
            target = assignment(c, outcome.writes)
            if target is not None and target[0] not in assigned:
                assigned[target[0]] = reduce_int(target[1], self.static_env)
            else:
                constraints.append(c)
        env = _StepEnv(self.static_env, assigned, self.dynamic, outcome.writes)
        parts: list[Formula] = [clause, action.domain_guard, *constraints, *self.guarantees]
        for w, e in assigned.items():
            v = self.model.var[w]
            parts.append(Cmp("<=", Const(v.lo), e))
            parts.append(Cmp("<=", e, Const(v.hi)))
        phi = reduce_formula(conj(*parts), env)
        if phi == FALSE:
            return
        effects = {w: e for w, e in assigned.items() if e != Var(w)}
        cost = reduce_int(action.cost, self.static_env)
        if not self.costs:
            cost = cost if isinstance(cost, Const) and cost.value >= 0 else Const(1)
        pens = [(w, reduce_formula(f, env)) for w, f in self.penalties] if self.costs else []
        goal = None
        if self.goal_multi is not None and {n for n, _ in keys(self.goal_multi)} & outcome.writes:
            goal = reduce_formula(prime(self.goal_multi), env)  # type: ignore[arg-type]
        free = tuple((w, True) for w in sorted(outcome.writes - assigned.keys(), key=self.order.__getitem__))
        node = _Node({}, {}, [], effects, cost, pens, goal)
        if not self._absorb(node, conjuncts(phi)):
            return
        for leaf in self._split(node, free):
            self._emit(label, action, leaf, clause_no if several_clauses else 0, outcome.writes)

    def _absorb(self, node: _Node, formulas: tuple[Formula, ...] | list[Formula]) -> bool:
        """Add conditions to ``node``: single-variable ones as allowed sets; False if unsatisfiable."""
        for f in formulas:
            if f == TRUE:
                continue
            if f == FALSE:
                return False
            ks = keys(f)
            if len(ks) != 1:
                node.multi.append(f)
                continue
            (key,) = ks
            vals = frozenset(k for k in node.allowed.get(key, self.domain(key))
                             if reduce_formula(f, {key: k}) == TRUE)
            if not vals:
                return False
            node.allowed[key] = vals
        return True

    def _split(self, node: _Node, free: tuple[Key, ...]) -> Iterator[_Node]:
        """Leaves of the Shannon expansion of ``node`` on current-state variables.

        Everything that must be constant at a leaf (written values, cost, penalties, the derived
        goal) is split on, and so is every current variable that shares a condition with a free
        next value (an outcome that is not an assignment): at the leaf the free values are then
        fixed to the smallest solution, as the reference semantics does.
        """
        score: dict[Key, int] = {}
        items = [*node.effects.values(), node.cost, *(f for _, f in node.penalties),
                 *([node.goal] if node.goal is not None else [])]
        for item in items:
            for k in keys(item):
                score[k] = score.get(k, 0) + 2
        for f in node.multi:
            ks = keys(f)
            linked = any(p for _, p in ks)
            for k in ks:
                score[k] = score.get(k, 0) + (2 if linked else 1)
        for k in [k for k in score if k[1]]:
            del score[k]
        if not score:
            leaf = self._fix_free(node, free)
            if leaf is not None:
                yield leaf
            return
        key = max(score, key=lambda k: (score[k], -len(node.allowed.get(k, self.domain(k))), k))
        for value in sorted(node.allowed.get(key, self.domain(key))):
            child = self._bind(node, {key: value})
            if child is not None:
                yield from self._split(child, free)

    def _bind(self, node: _Node, env: dict[Key, int]) -> _Node | None:
        """``node`` with some values fixed; None when its conditions become unsatisfiable."""
        allowed = dict(node.allowed)
        for key, value in env.items():
            if value not in allowed.pop(key, self.domain(key)):
                return None
        child = _Node({**node.rho, **env}, allowed, [],
                      {w: reduce_int(e, env) for w, e in node.effects.items()},
                      reduce_int(node.cost, env),
                      [(w, reduce_formula(f, env)) for w, f in node.penalties],
                      reduce_formula(node.goal, env) if node.goal is not None else None)
        if not self._absorb(child, [reduce_formula(f, env) for f in node.multi]):
            return None
        return child

    def _fix_free(self, node: _Node, free: tuple[Key, ...]) -> _Node | None:
        """Fix the free next values (declaration order) to the smallest solution of the conditions."""
        if not free:
            return node
        chosen: dict[Key, int] = {}

        def search(i: int, multi: list[Formula]) -> bool:
            if i == len(free):
                return all(f == TRUE for f in multi)
            key = free[i]
            for value in sorted(node.allowed.get(key, self.domain(key))):
                env = {key: value}
                reduced = [reduce_formula(f, env) for f in multi]
                if FALSE in reduced:
                    continue
                chosen[key] = value
                if search(i + 1, reduced):
                    return True
            return False

        if not search(0, list(node.multi)):
            return None
        return self._bind(node, chosen)

    def _emit(self, label: str, action: Action, leaf: _Node, clause_no: int,
              writes: frozenset[str]) -> None:
        pre_pos: set[str] = set()
        pre_neg: set[str] = set()
        known: dict[str, frozenset[int]] = {}
        for (name, primed), k in leaf.rho.items():
            if not primed:
                known[name] = frozenset((k,))
        for (name, primed), vals in leaf.allowed.items():
            assert not primed, "primed conditions are split on"
            known[name] = vals
        for name, vals in known.items():
            self.literals(name, vals, pre_pos, pre_neg)
        add: set[str] = set()
        delete: set[str] = set()
        for w in writes:
            if w in leaf.effects:
                e = leaf.effects[w]
                assert isinstance(e, Const), f"{label}: effect on {w} not ground"
                value = e.value
            elif (w, True) in leaf.rho:
                value = leaf.rho[(w, True)]
            else:
                continue  # identity assignment
            var = self.model.var[w]
            if not var.lo <= value <= var.hi:
                return
            before = known.get(w, frozenset(var.domain))
            if before == {value}:
                continue
            if var.is_bool:
                (add if value else delete).add(w)
            else:
                add.add(int_atom(w, value))
                delete.update(int_atom(w, k) for k in before if k != value)
        if not add and not delete:
            self.noops += 1
            return
        if leaf.goal is not None:
            assert leaf.goal in (TRUE, FALSE), f"{label}: goal not ground"
            (add if leaf.goal == TRUE else delete).add(GOAL_ATOM)
        assert isinstance(leaf.cost, Const), f"{label}: cost not ground"
        cost = leaf.cost.value
        if self.costs:
            cost += sum(w for w, f in leaf.penalties if f == TRUE)
            if cost < 0:
                raise UnsupportedError(f"action {action.name} ({action.pos}) has a negative cost {cost}")
        add -= pre_pos
        delete -= pre_neg
        parts = [f"#{clause_no}"] if clause_no else []
        order = self.order
        for (name, primed), k in sorted(leaf.rho.items(), key=lambda kv: order[kv[0][0]]):
            if not primed:
                parts.append(f"{name}={k}")
        name = label + ("{" + ",".join(parts) + "}" if parts else "")
        self.ops.append((name, label, frozenset(pre_pos), frozenset(pre_neg), frozenset(add),
                         frozenset(delete), cost, ()))

    def literals(self, name: str, vals: frozenset[int], pos: set[str], neg: set[str]) -> None:
        """Add the atoms that say ``name`` takes a value in ``vals`` (nothing when every value is)."""
        var = self.model.var[name]
        if len(vals) == var.size:
            return
        if var.is_bool:
            (pos if 1 in vals else neg).add(name)
        elif len(vals) == 1:
            pos.add(int_atom(name, next(iter(vals))))
        else:
            neg.update(int_atom(name, k) for k in var.domain if k not in vals)


def assignment(c: Formula, writes: frozenset[str]) -> tuple[str, IntExpr] | None:
    """``(x, e)`` when ``c`` is ``x' = e`` (or a literal ``x'`` / ``!x'``) with ``e`` unprimed."""
    if isinstance(c, Var) and c.primed and c.name in writes:
        return c.name, Const(1)
    if isinstance(c, Not) and isinstance(c.arg, Var) and c.arg.primed and c.arg.name in writes:
        return c.arg.name, Const(0)
    if isinstance(c, Cmp) and c.op == "=":
        for lhs, rhs in ((c.left, c.right), (c.right, c.left)):
            if isinstance(lhs, Var) and lhs.primed and lhs.name in writes and not has_prime(rhs):
                return lhs.name, rhs
    return None


def sys_actions(model: Model) -> tuple[Action, ...]:
    """The ``SYS`` actions, tag by tag and by number."""
    return tuple(a for a in model.iter_actions() if is_sys_tag(a.tag))


def check_classical(model: Model) -> None:
    """Refuse what the sequential classical reading cannot represent (one Goal, one SYS tag)."""
    if not model.goals:
        raise UnsupportedError("the problem has no Goal")
    if len(model.goals) > 1:
        raise UnsupportedError(f"{len(model.goals)} Goals; the classical reading plans to one Goal "
                               f"(spec section 7)")
    if len(model.sys_tags) > 1:
        raise UnsupportedError(f"{len(model.sys_tags)} SYS tags with actions act in parallel "
                               f"({', '.join(model.sys_tags)}); the classical reading is sequential")


MAX_DOMAIN = 4096   # values of one integer variable that grounding enumerates


def ground(model: Model, determinisation: str = "first", initial: Mapping[str, int] | None = None,
           *, costs: bool = True, deadline: Deadline | None = None, relevance: bool = False) -> GroundTask:
    """The grounded classical task of ``model`` (first outcome or all-outcomes determinisation).

    ``initial`` replaces the initial state (missing values are completed from ``Init``);
    ``costs=False`` skips Penalty and state-dependent COST (such operators cost 1), which grounds
    fewer operators. ``relevance`` drops what no goal needs (``relevance.relevant``). Each
    action is checked against ``deadline``; an integer variable with more than ``MAX_DOMAIN``
    values that an action writes raises ``TooLargeError``.
    """
    if determinisation not in DETERMINISATIONS:
        raise OptionError(f"determinisation {determinisation!r}: expected one of "
                          f"{', '.join(DETERMINISATIONS)}")
    deadline = deadline or Deadline.never()
    check_classical(model)
    actions = sys_actions(model)
    dynamic = frozenset().union(*(a.writes for a in actions)) if actions else frozenset()
    _refuse_huge_domains(model, dynamic)
    s0, open_vars = classical_initial(model, initial)
    static = [v.name for v in model.variables if v.name not in dynamic]
    static_env: dict[Key, int] = {}
    for name in static:
        static_env[(name, False)] = s0[name]
        static_env[(name, True)] = s0[name]
    goal_single, goal_multi = _split_goal(model, static_env)
    guarantees = tuple(g for g in (reduce_formula(c.formula, static_env) for c in model.guarantees)
                       if g != TRUE)
    penalties = tuple((p.weight, reduce_formula(prime(p.formula), static_env))  # type: ignore[arg-type]
                      for p in model.penalties) if costs else ()
    b = _Builder(model, dynamic, static_env, guarantees, penalties, goal_multi, costs)
    notes: list[str] = []
    literal = _ground_actions(b, actions, determinisation, notes, deadline)
    atoms, meaning, index = _atoms(model, dynamic, s0, goal_multi)
    init_atoms = {index[v.name] for v in model.variables if v.is_bool and s0[v.name]}
    init_atoms |= {index[int_atom(v.name, s0[v.name])] for v in model.variables if not v.is_bool}
    if goal_multi is not None and reduce_formula(goal_multi, {(n, False): k for n, k in s0.items()}) == TRUE:
        init_atoms.add(index[GOAL_ATOM])
    goal_pos: set[str] = {GOAL_ATOM} if goal_multi is not None else set()
    goal_neg: set[str] = set()
    for name, vals in goal_single:
        b.literals(name, vals, goal_pos, goal_neg)
    operators = _operators(b, index, deadline)
    raw = GroundTask(tuple(atoms), tuple(operators), frozenset(init_atoms),
                     frozenset(index[x] for x in goal_pos), frozenset(index[x] for x in goal_neg),
                     name=model.domain, meaning=tuple(meaning))
    deadline.check("relaxed reachability of the grounded task")
    task = _prune(raw, model)
    dropped = 0
    if relevance:
        before = len(task.operators)
        task = relevant(task)
        dropped = before - len(task.operators)
    notes += _notes(model, s0, open_vars, static, guarantees, goal_multi, costs, actions, static_env)
    notes.append(f"{len(operators)} operators grounded ({b.noops} without effect dropped), "
                 f"{len(task.operators) + dropped} relaxed-reachable"
                 + (f", {dropped} of them irrelevant to the goal and dropped" if dropped else ""))
    log.debug("grounded %s: %d atoms, %d operators (%d actions as literal actions)", model.domain,
              len(task.atoms), len(task.operators), literal)
    return replace(task, notes=tuple(notes))


def _refuse_huge_domains(model: Model, dynamic: frozenset[str]) -> None:
    """``TooLargeError`` for an integer variable an action writes with more than ``MAX_DOMAIN`` values."""
    for v in model.variables:
        if v.name in dynamic and not v.is_bool and v.size > MAX_DOMAIN:
            raise TooLargeError(
                f"variable {v.name} ({v.pos}) has {v.size} values, more than the {MAX_DOMAIN} that "
                f"grounding enumerates; the gr1 backend bit-blasts it, and sat with "
                f"--opt encoding=smt keeps it a bounded integer")


def _ground_actions(b: _Builder, actions: tuple[Action, ...], determinisation: str, notes: list[str],
                    deadline: Deadline) -> int:
    """Every kept (action, outcome, clause) into ``b.ops``; literal actions without expansion.

    Returns how many actions were literal (``adlne.grounding.literal``).
    """
    booleans = frozenset(n for n in b.dynamic if b.model.var[n].is_bool)
    fast = not b.guarantees and not b.penalties and b.goal_multi is None
    literal = 0
    for count, a in enumerate(actions):
        if not count & 63:
            deadline.progress("grounding actions", count, len(actions))
        if determinisation == "first":
            kept = [(a.name, a.outcomes[0])]
            if len(a.outcomes) > 1:
                notes.append(f"{a.name}: kept the first of {len(a.outcomes)} outcomes")
        else:
            kept = [(f"{a.name}#{k}", o) for k, o in enumerate(a.outcomes, start=1)]
        cost = reduce_int(a.cost, b.static_env)
        for label, outcome in kept:
            ops = literal_operators(a, outcome, b.static_env, booleans) \
                if fast and isinstance(cost, Const) and cost.value >= 0 else None
            if ops is not None:
                literal += 1
                several = len(a.precondition) > 1
                for i, (pp, pn, ad, de, effects) in enumerate(ops, start=1):
                    name = f"{label}{{#{i}}}" if several else label
                    b.ops.append((name, label, pp, pn, ad, de, cost.value, effects))
                continue
            for i, clause in enumerate(a.precondition, start=1):
                b.ground(label, a, outcome, i, clause.formula, len(a.precondition) > 1)
    return literal


def _atoms(model: Model, dynamic: frozenset[str], s0: Mapping[str, int], goal_multi: Formula | None):
    """Atoms: every variable in declaration order (a static one with its one value), then <goal>."""
    atoms: list[str] = []
    meaning: list[tuple[str, int]] = []
    for v in model.variables:
        if v.is_bool:
            atoms.append(v.name)
            meaning.append((v.name, 1))
        else:
            for k in (v.domain if v.name in dynamic else (s0[v.name],)):
                atoms.append(int_atom(v.name, k))
                meaning.append((v.name, k))
    if goal_multi is not None:
        atoms.append(GOAL_ATOM)
        meaning.append((GOAL_ATOM, 1))
    return atoms, meaning, {a: i for i, a in enumerate(atoms)}


def _operators(b: _Builder, index: Mapping[str, int], deadline: Deadline) -> list[GroundOperator]:
    """The builder's operators by atom index, duplicates dropped."""
    def ix(names: frozenset[str]) -> frozenset[int]:
        return frozenset(index[x] for x in names)

    seen: set[tuple] = set()
    operators: list[GroundOperator] = []
    for count, (name, label, pp, pn, ad, de, cost, effects) in enumerate(b.ops):
        if not count & 1023:
            deadline.check("indexing operators")
        sig = (label, pp, pn, ad, de, cost, effects)
        if sig in seen:
            continue
        seen.add(sig)
        operators.append(GroundOperator(name, label, ix(pp), ix(pn), ix(ad), ix(de), cost,
                                        tuple(CondEffect(ix(cp), ix(cn), ix(ea), ix(ed))
                                              for cp, cn, ea, ed in effects)))
    return operators


def _notes(model: Model, s0: Mapping[str, int], open_vars, static: list[str], guarantees, goal_multi,
           costs: bool, actions: tuple[Action, ...], static_env) -> list[str]:
    """What the classical reading changed, for ``GroundTask.notes``."""
    notes = [f"Init leaves {name} open: fixed to its smallest allowed value {s0[name]}" for name in open_vars]
    if model.env_tags or model.inputs or model.assumptions or model.fairness:
        notes.append("environment frozen: ENV actions never fire; inputs keep their initial values; "
                     "Assume and Fairness ignored")
    if static:
        shown = ", ".join(f"{n}={s0[n]}" for n in static[:12]) + (" ..." if len(static) > 12 else "")
        notes.append(f"{len(static)} variable(s) no SYS action writes are static: {shown}")
    if guarantees:
        notes.append(f"{len(guarantees)} guarantee(s) compiled into the operators' preconditions")
    if goal_multi is not None:
        notes.append(f"the goal is a derived atom {GOAL_ATOM} kept up to date by every operator")
    if not costs and (model.penalties or any(not isinstance(reduce_int(a.cost, static_env), Const)
                                             for a in actions)):
        notes.append("costs not grounded: Penalty ignored, state-dependent COST counted as 1")
    return notes


def _split_goal(model: Model, static_env: Mapping[Key, int]
                ) -> tuple[list[tuple[str, frozenset[int]]], Formula | None]:
    """The goal's single-variable conjuncts (as allowed values) and the rest (None when empty).

    A goal that no value of a variable meets, or that the statics make false, is the rest FALSE:
    the derived goal atom that nothing adds.
    """
    goal = reduce_formula(model.goals[0].formula, static_env)
    if goal == FALSE:
        return [], FALSE
    single: dict[str, frozenset[int]] = {}
    multi: list[Formula] = []
    for c in conjuncts(goal):
        ks = keys(c)
        if len(ks) != 1:
            multi.append(c)
            continue
        (key,) = ks
        vals = frozenset(k for k in single.get(key[0], model.var[key[0]].domain)
                         if reduce_formula(c, {key: k}) == TRUE)
        if not vals:
            return [], FALSE
        single[key[0]] = vals
    return list(single.items()), (conj(*multi) if multi else None)


def _prune(task: GroundTask, model: Model) -> GroundTask:
    """Keep relaxed-reachable operators and the integer values they can reach; build the groups."""
    pos, _neg, reachable = relaxed_reachable(task)
    keep_atom = []
    for i, (name, value) in enumerate(task.meaning):
        var = model.var.get(name)
        drop = var is not None and not var.is_bool and i not in pos \
            and i not in task.goal_pos and i not in task.goal_neg
        keep_atom.append(not drop)
    new_index = {}
    for i, k in enumerate(keep_atom):
        if k:
            new_index[i] = len(new_index)

    def remap(s: frozenset[int]) -> frozenset[int]:
        return frozenset(new_index[a] for a in s if a in new_index)

    ops = []
    for j in sorted(reachable):
        op = task.operators[j]
        assert op.pre_pos <= new_index.keys() and op.add <= new_index.keys()
        effects = tuple(CondEffect(remap(e.cond_pos), remap(e.cond_neg), remap(e.add), remap(e.delete))
                        for e in op.effects if e.cond_pos <= new_index.keys())
        ops.append(GroundOperator(op.name, op.action, remap(op.pre_pos), remap(op.pre_neg),
                                  remap(op.add), remap(op.delete), op.cost, effects))
    atoms = tuple(a for i, a in enumerate(task.atoms) if keep_atom[i])
    meaning = tuple(m for i, m in enumerate(task.meaning) if keep_atom[i])
    of_var: dict[str, list[int]] = {}      # each variable's kept atoms in index order: one pass
    for i, (n, _) in enumerate(task.meaning):
        if i in new_index:
            of_var.setdefault(n, []).append(new_index[i])
    groups = [tuple(of_var.get(v.name, ())) for v in model.variables if not v.is_bool]
    return GroundTask(atoms, tuple(ops), remap(task.initial), remap(task.goal_pos), remap(task.goal_neg),
                      tuple(groups), (), task.name, meaning)

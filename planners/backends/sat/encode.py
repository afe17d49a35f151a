"""Planning as satisfiability: a grounded task unrolled step by step into one incremental SAT solver.

The encoding is Kautz & Selman's (ECAI 1992; KR 1996, "Pushing the envelope") with explanatory
frame axioms, and the ∀-step parallel semantics of Rintanen, Heljanko & Niemelä (AIJ 2006,
"Planning as satisfiability: parallel plans and algorithms for plan search"). For every step
``t`` there is a variable per atom and per operator; an operator implies its preconditions at
``t`` and its effects at ``t + 1``; an atom changes only if an operator that changes it is
taken (explanatory frame axioms). Sequential plans take exactly one operator per step (an
at-most-one constraint from ``pysat.card``); ∀-step plans take any non-empty set of pairwise
non-interfering operators (none falsifies another's precondition or contradicts its effects,
so every order gives the same state). Each integer variable's atoms form an exactly-one group
at every step. Guarantees are already compiled into the operators by the grounder.

Atoms and operators that the relaxed planning graph (``adlne.grounding.relaxed``) does not reach
by layer ``t`` are constants at ``t``, so early layers are small. The horizon grows in the same
solver: the goal at horizon ``T`` is activated by an assumption literal ``g_T``, so the first
satisfiable horizon is the optimum and every smaller one has been refuted. Two further groups
of clauses are optional: landmark constraints (each landmark occurs by ``T``; with ``k``
disjoint landmarks and one operator per step, at most ``T - k`` steps are not the first
occurrence of a landmark, a counting argument that CDCL cannot find by itself, as on the
pigeonhole formulas), and loop-free path constraints (all states differ) under one literal
``λ``, used to prove that no longer plan can exist. The mutex groups of invariant synthesis
(``adlne.grounding.invariants``, Helmert 2009) are at-most-one constraints at every step, as
Rintanen's planners add invariants: they hold in every reachable state, so they cut only
assignments that no execution has. ∃-step plans (the satisficing ``steps=exists``) run each
step's operators in index order, one chain per atom forbidding an operator after an earlier one
that falsifies its precondition (RHN 2006, section 5); their steps may be empty. The optional
ordering constraints (``order``) keep sequential plans in the lexicographic normal form of their
trace (or forbid only adjacent inversions of commuting operators), a symmetry breaking that loses
no shortest plan.

What the groups imply is not written (``implied``, ``_group_frames``): with ``g`` a group (an
exactly-one group of ``task.groups`` or a mutex group) and its at-most-one at ``t + 1``, an
operator that adds ``b`` of ``g`` falsifies every other atom ``a`` of ``g`` already (from
``-o | b'`` and the at-most-one), so its delete clause ``-o | -a'`` is left out; and the frame
``-a | a' | deleters of a`` names one literal ``M_g`` (``-M_g | movers of g``, once per group and
step) instead of the deleters that add an atom of ``g``: a mover that does not delete ``a`` cannot
run in a reachable state with ``a`` (its successor would break the invariant), so by induction
from the initial state every state is the successor of the one before, as in the full encoding,
and the plans of every length are the same (a test enumerates them). On the vault, where each of
the ``N`` moves deletes ``N`` cabinets, a step has ``O(N)`` clauses instead of ``O(N^2)``. Past
the relaxed layers every step has the same structure, so a step's clauses are the last step's
with its block of variables moved (``Template``, checked equal on two steps; sequential steps
without ordering, redundancy or loop-free constraints), one numpy shift instead of a clause at a
time in Python.
"""

from __future__ import annotations

import time
from bisect import bisect_right
from dataclasses import dataclass, field

from pysat.card import CardEnc, EncType
from pysat.solvers import Solver

from adlne.errors import BackendError, UnsupportedError
from adlne.grounding.relaxed import Levels, relaxed_levels
from adlne.grounding.task import GroundTask

from .commuting import dependent
from .frames import group_frames
from .landmarks import Landmarks
from .solving import SolverCalls
from .template import Step, Template

ORDERS = ("lex", "adjacent", "off")


AMO_ENCODINGS = {"pairwise": EncType.pairwise, "seqcounter": EncType.seqcounter,
                 "ladder": EncType.ladder, "bitwise": EncType.bitwise, "totalizer": EncType.totalizer,
                 "cardnetwrk": EncType.cardnetwrk, "sortnetwrk": EncType.sortnetwrk}


@dataclass
class Encoding:
    """The incremental formula of a task up to the current horizon, with its solver."""

    task: GroundTask
    solver_name: str = "cadical195"
    parallel: bool = False
    amo: str = "ladder"
    landmarks: Landmarks | None = None
    loopfree: bool = False
    mutexes: tuple[frozenset[int], ...] = ()   # mutex groups (adlne.grounding.invariants)
    order: str = "off"   # sequential: commuting operators in index order (ORDERS)
    exists: bool = False   # parallel: ∃-step (one fixed order) instead of ∀-step (every order)
    redundant: dict[int, frozenset[int]] = field(default_factory=dict)   # sequential (redundancy)
    implied: bool = True   # leave out the clauses that the groups imply (see _group_frames)
    stable: bool = True   # the first horizon solved by CaDiCaL in stable mode only (_stable_first)
    horizon: int = 0
    levels: Levels = field(init=False)
    seconds_encoding: float = 0.0

    def __post_init__(self) -> None:
        try:
            self.solver = Solver(name=self.solver_name)
        except Exception as exc:  # pysat raises a bare exception for unknown names
            raise BackendError(f"cannot start SAT solver {self.solver_name!r}: {exc}") from None
        self.calls = SolverCalls(self.solver, self.solver_name, self.stable)
        task = self.task
        self.levels = relaxed_levels(task)
        self.top = 1
        self.true = 1
        self.solver.add_clause([self.true])
        self.atom_vars: list[dict[int, int]] = []  # per step: atom -> variable
        self.op_vars: list[dict[int, int]] = []    # per step: operator -> variable
        self.goal_lits: dict[int, int] = {}
        self.lam: int | None = None
        n = len(task.atoms)
        self.adders: list[list[int]] = [[] for _ in range(n)]
        self.deleters: list[list[int]] = [[] for _ in range(n)]
        self.need_pos: list[list[int]] = [[] for _ in range(n)]
        self.need_neg: list[list[int]] = [[] for _ in range(n)]
        # conditional effects: (operator, effect index) that may add / delete each atom
        self.cond_adders: list[list[tuple[int, int]]] = [[] for _ in range(n)]
        self.cond_deleters: list[list[tuple[int, int]]] = [[] for _ in range(n)]
        if self.parallel and task.has_conditional_effects:
            op = next(o for o in task.operators if o.effects)
            kind = ("exists", "∃") if self.exists else ("parallel", "∀")
            raise UnsupportedError(f"steps={kind[0]}: conditional effects (operator {op.name}) are not "
                                   f"supported by the {kind[1]}-step encoding; use steps=sequential")
        for j, op in enumerate(task.operators):
            if self.levels.ops[j] is None:
                continue
            for k, e in enumerate(op.effects):
                for a in e.add:
                    self.cond_adders[a].append((j, k))
                for a in e.delete:
                    self.cond_deleters[a].append((j, k))
            for a in op.add:
                self.adders[a].append(j)
            for a in op.delete:
                self.deleters[a].append(j)
            for a in op.pre_pos:
                self.need_pos[a].append(j)
            for a in op.pre_neg:
                self.need_neg[a].append(j)
        self._group_frames()
        self.counting = bool(self.landmarks and self.landmarks.disjoint and not self.parallel)
        self.landmark_union = frozenset().union(*self.landmarks.disjoint) if self.counting else frozenset()
        self.occ: list[list[int]] = [[-self.true] for _ in (self.landmarks.disjoint if self.counting else ())]
        self.repeat: list[int] = []
        self.dependent: list[frozenset[int]] = []
        self.ladders: list[tuple[list[int], list[int]]] = []   # per step: sorted operators, ladder
        self.movable: list[dict[int, int]] = []   # per step t: operator j -> X_j^t (see _order_step)
        self.pending: list[dict[int, int]] = []   # per step t: operator j -> P_j^t (_redundancy_step)
        if self.order not in ORDERS:
            raise BackendError(f"unknown order {self.order!r}: expected one of {', '.join(ORDERS)}")
        finite = [x for x in (*self.levels.ops, *self.levels.pos, *self.levels.neg) if x is not None]
        self.stable_from = max(finite, default=0) + 2   # every later step has the same structure
        self._log: list[list[int]] | None = None   # the clauses of the step being logged
        self._last: Step | None = None
        self.starts: list[int] = []   # per step: the variables before the step's block
        self.template: Template | None = None
        start = time.perf_counter()
        if self.order != "off" and not self.parallel:
            self.dependent = dependent(task, self.levels)
        self._state_layer(0)
        self.seconds_encoding += time.perf_counter() - start
        if self.loopfree:
            self.enable_loopfree()

    def _group_frames(self) -> None:
        """What the groups make redundant (``frames.group_frames``; nothing when not ``implied``)."""
        groups = (*map(frozenset, self.task.groups), *self.mutexes) if self.implied else ()
        gf = group_frames(self.task, self.levels, groups, self.adders, self.deleters)
        self.implied_deletes, self.frame_group = gf.implied_deletes, gf.frame_group
        self.frame_rest, self.movers = gf.frame_rest, gf.movers

    # --- variables and clauses -------------------------------------------------------------
    def _new(self) -> int:
        self.top += 1
        return self.top

    def atom(self, a: int, t: int) -> int:
        """The literal of atom ``a`` at step ``t`` (``±true`` when the relaxation fixes it)."""
        v = self.atom_vars[t].get(a)
        if v is not None:
            return v
        return self.true if a in self.task.initial else -self.true

    def _add(self, clauses: list[list[int]]) -> None:
        t, f = self.true, -self.true
        out = []
        for c in clauses:
            if t in c:
                continue
            c2 = [x for x in c if x != f]
            out.append(c2 if c2 else [f])
        if self._log is not None:
            self._log += out
        self.solver.append_formula(out)

    def _amo(self, lits: list[int]) -> list[list[int]]:
        if len(lits) <= 1:
            return []
        if len(lits) <= 5 or self.amo == "pairwise":
            return [[-lits[i], -lits[j]] for i in range(len(lits)) for j in range(i + 1, len(lits))]
        enc = CardEnc.atmost(lits=lits, bound=1, top_id=self.top, encoding=AMO_ENCODINGS[self.amo])
        self.top = max(self.top, enc.nv)
        return [list(c) for c in enc.clauses]

    def _state_layer(self, t: int) -> None:
        lv = self.levels
        layer: dict[int, int] = {}
        for a in range(len(self.task.atoms)):
            p, q = lv.pos[a], lv.neg[a]
            if p is not None and q is not None and p <= t and q <= t:
                layer[a] = self._new()
        self.atom_vars.append(layer)
        clauses: list[list[int]] = []
        for g in self.task.groups:
            lits = [self.atom(a, t) for a in sorted(g)]
            if self.true in lits:
                clauses += [[-x] for x in lits if x != self.true]
                continue
            lits = [x for x in lits if x != -self.true]
            clauses.append(lits)
            clauses += self._amo(lits)
        clauses += self._mutex_clauses(t)
        self._add(clauses)

    def _mutex_clauses(self, t: int) -> list[list[int]]:
        """At most one atom of each mutex group at step ``t``: invariants of every reachable
        state, so no plan is lost, but the solver need not learn them at every step."""
        out: list[list[int]] = []
        for g in self.mutexes:
            lits = [self.atom(a, t) for a in sorted(g)]
            if self.true in lits:
                out += [[-x] for x in lits if x not in (self.true, -self.true)]
                continue
            out += self._amo([x for x in lits if x != -self.true])
        return out

    def extend(self) -> None:
        """Add the transition from the current horizon ``t`` to ``t + 1``: past the relaxed
        layers, the last step's clauses shifted by a variable offset (``Template``)."""
        start = time.perf_counter()
        if self.template is not None and self.lam is None:
            self._extend_shifted()
        else:
            self._extend_logged()
        self.seconds_encoding += time.perf_counter() - start

    def _shiftable(self) -> bool:
        return (not self.parallel and self.order == "off" and not self.redundant and self.lam is None
                and self.horizon >= self.stable_from)

    def _extend_logged(self) -> None:
        """``_extend`` that keeps a stable step's clauses and variables, and makes the template once
        two stable steps are the same up to the offset."""
        if not self._shiftable():
            self._last = None
            self._extend()
            return
        top, self._log = self.top, []
        self._extend()
        step = Step(self.starts[-2], top, self.top, self._log, self.op_vars[-1], self.atom_vars[-1],
                    [occ[-1] for occ in self.occ], self.repeat[-1] if self.counting else None)
        self._log = None
        if self._last is not None:
            self.template = Template.of(self._last, step)
        self._last = step

    def _extend_shifted(self) -> None:
        """Step ``t`` as the template's step shifted by ``(t - template step)`` offsets."""
        tpl = self.template
        assert tpl is not None
        d = self.top - tpl.top
        self.starts.append(self.top)
        ops_t = {j: v + d for j, v in tpl.ops.items()}
        self.op_vars.append(ops_t)
        self.atom_vars.append({a: v + d for a, v in tpl.atoms.items()})
        for occ, v in zip(self.occ, tpl.occ):
            occ.append(v + d)
        if tpl.repeat is not None:
            self.repeat.append(tpl.repeat + d)
        self.solver.append_formula(tpl.moved(self.starts[-2], self.top))
        self.top += tpl.size
        self._prefer_idle(ops_t)
        self.horizon += 1

    def _extend(self) -> None:
        self.starts.append(self.top)
        t = self.horizon
        task, lv = self.task, self.levels
        ops_t = {j: self._new() for j, level in enumerate(lv.ops) if level is not None and level <= t}
        self.op_vars.append(ops_t)
        self._state_layer(t + 1)
        clauses: list[list[int]] = []
        atom = self.atom
        fired: dict[tuple[int, int], int] = {}
        for j, o in ops_t.items():
            op = task.operators[j]
            clauses += [[-o, atom(a, t)] for a in sorted(op.pre_pos)]   # sorted: the same clauses
            clauses += [[-o, -atom(a, t)] for a in sorted(op.pre_neg)]  # in the same order, any hash seed
            if op.effects:
                clauses += self._conditional(j, o, t, fired)
            clauses += [[-o, atom(a, t + 1)] for a in sorted(op.add)]
            clauses += [[-o, -atom(a, t + 1)] + [fired[(j, k)] for k, e in enumerate(op.effects) if a in e.add]
                        for a in sorted(op.delete) if (j, a) not in self.implied_deletes]
        moved: dict[int, int] = {}   # group -> M_g at this step (see _group_frames)
        for a in range(len(task.atoms)):
            now, nxt = atom(a, t), atom(a, t + 1)
            if abs(now) == self.true and abs(nxt) == self.true:
                continue
            clauses.append([now, -nxt] + [ops_t[j] for j in self.adders[a] if j in ops_t]
                           + [fired[x] for x in self.cond_adders[a] if x in fired])
            g = self.frame_group[a]
            extra = []
            if g is not None:
                if g not in moved:
                    moved[g] = self._new()
                    clauses.append([-moved[g]] + [ops_t[j] for j in self.movers[g] if j in ops_t])
                extra = [moved[g]]
            clauses.append([-now, nxt] + extra + [ops_t[j] for j in self.frame_rest[a] if j in ops_t]
                           + [fired[x] for x in self.cond_deleters[a] if x in fired])
        lits = list(ops_t.values())
        if not self.exists:
            clauses.append(lits)   # ∃-step steps may be empty: a goal before the horizon is a plan
        if self.parallel:
            clauses += self._exists_chains(ops_t) if self.exists else self._interference(ops_t)
        else:
            clauses += self._amo(lits)
        if self.lam is not None:
            clauses += self._distinct_from_earlier(t + 1)
        if self.counting:
            clauses += self._landmark_step(t, ops_t)
        if self.dependent and self.order != "off":
            clauses += self._order_step(t, ops_t)
        if self.redundant and not self.parallel:
            clauses += self._redundancy_step(t, ops_t)
        self._add(clauses)
        self._prefer_idle(ops_t)
        self.horizon = t + 1

    def _prefer_idle(self, ops_t: dict[int, int]) -> None:
        """The solver tries an operator false first (CaDiCaL then also leaves out its "lucky"
        phases): on the vault's tight horizons (every landmark once) the default phases hit
        heavy tails, 60 s and more against under a second (README, ``sat`` section)."""
        try:
            self.solver.set_phases([-v for v in ops_t.values()])
        except NotImplementedError:
            pass

    def _redundancy_step(self, t: int, ops_t: dict[int, int]) -> list[list[int]]:
        """``P_j^t``: operator ``j`` was taken at some step up to ``t`` and every operator since
        commutes with it, so it could move next to the operator at ``t + 1``; no operator that
        composes with it (``redundancy.redundant_pairs``) may follow. Only forced upwards."""
        if not self.dependent:
            self.dependent = dependent(self.task, self.levels)
        prev = self.pending[t - 1] if t > 0 else {}
        here: dict[int, int] = {}
        self.pending.append(here)
        clauses: list[list[int]] = []
        for j1, after in self.redundant.items():
            p = prev.get(j1)
            if p is not None:
                clauses += [[-p, -ops_t[j2]] for j2 in after if j2 in ops_t]
            if p is None and j1 not in ops_t:
                continue
            here[j1] = v = self._new()
            if j1 in ops_t:
                clauses.append([-ops_t[j1], v])
            if p is not None:
                clauses.append([-p, v] + [ops_t[j] for j in self.dependent[j1] if j in ops_t])
        return clauses

    def _order_step(self, t: int, ops_t: dict[int, int]) -> list[list[int]]:
        """Plans in the lexicographic normal form of their trace (Anisimov & Knuth 1979): operators
        that commute can be reordered without changing the plan's states at its ends, and each
        class of reorderings has one member with no factor ``b u a`` where ``a < b`` and ``a``
        commutes with ``b`` and with every operator of ``u``; so every shortest plan has a
        reordering of this form, of the same length (a strengthening of the sequential redundancy
        constraints of Rintanen, Heljanko & Niemelä 2006). ``order=adjacent`` forbids only the
        factors with an empty ``u``. A ladder ``g_p`` ("the operator at ``t`` is after the
        ``p``-th") and ``X_j^t`` ("``j`` could move before some ``b > j`` at or before ``t``")
        make it linear in the number of non-commuting pairs; both are only forced upwards."""
        order = sorted(ops_t)
        ladder = [self._new() for _ in order[:-1]]
        clauses: list[list[int]] = [[-ops_t[order[p + 1]], g] for p, g in enumerate(ladder)]
        clauses += [[-ladder[p], ladder[p - 1]] for p in range(1, len(ladder))]
        self.ladders.append((order, ladder))
        lex = self.order == "lex"
        prev = self.movable[t - 1] if t > 0 else {}
        here: dict[int, int] = {}
        self.movable.append(here)
        for j, level in enumerate(self.levels.ops):
            if level is None or level > t + 1:
                continue
            dep = self.dependent[j]
            r = bisect_right(order, j)   # operators of step t with an index at most j
            before = prev.get(j) if lex else None
            if r == len(order) and before is None:
                continue
            x = self._new()
            here[j] = x
            if r < len(order):
                clauses.append(([-ladder[r - 1]] if r > 0 else []) + [x] +
                               [ops_t[i] for i in dep if i > j and i in ops_t])
            if before is not None:
                clauses.append([-before, x] + [ops_t[i] for i in dep if i in ops_t])
        clauses += [[-o, -prev[j]] for j, o in ops_t.items() if j in prev]
        return clauses

    def _conditional(self, j: int, o: int, t: int, fired: dict[tuple[int, int], int]) -> list[list[int]]:
        """``z <-> o & condition`` per conditional effect of operator ``j`` at ``t``, and its effects
        (a delete holds unless an add of the same atom by this operator fires: delete-then-add)."""
        op = self.task.operators[j]
        atom = self.atom
        clauses: list[list[int]] = []
        for k, e in enumerate(op.effects):
            z = self._new()
            fired[(j, k)] = z
            cond = [atom(a, t) for a in sorted(e.cond_pos)] + [-atom(a, t) for a in sorted(e.cond_neg)]
            clauses.append([-z, o])
            clauses += [[-z, c] for c in cond]
            clauses.append([z, -o] + [-c for c in cond])
        for k, e in enumerate(op.effects):
            z = fired[(j, k)]
            clauses += [[-z, atom(a, t + 1)] for a in sorted(e.add)]
            for a in sorted(e.delete):
                if a in op.add:
                    continue
                rescue = [fired[(j, m)] for m, f in enumerate(op.effects) if a in f.add]
                clauses.append([-z, -atom(a, t + 1)] + rescue)
        return clauses

    def _interference(self, ops_t: dict[int, int]) -> list[list[int]]:
        """∀-step: no operator deletes what another needs or adds, nor adds what another must not hold."""
        clauses: list[list[int]] = []
        for a in range(len(self.task.atoms)):
            dels = [j for j in self.deleters[a] if j in ops_t]
            adds = [j for j in self.adders[a] if j in ops_t]
            if dels:
                others = sorted(set(self.need_pos[a] + adds) & ops_t.keys())
                clauses += self._forbid(ops_t, dels, others)
            if adds:
                others = [j for j in self.need_neg[a] if j in ops_t]
                clauses += self._forbid(ops_t, adds, others)
        return clauses

    def _exists_chains(self, ops_t: dict[int, int]) -> list[list[int]]:
        """∃-step (Rintanen, Heljanko & Niemelä 2006, section 5, the linear encoding): a step's
        operators run in index order, so none may falsify the precondition of a later one; one
        chain per atom, ``y`` = "an earlier operator of the step deletes (adds) it"."""
        clauses: list[list[int]] = []
        for a in range(len(self.task.atoms)):
            for breakers, needers in ((self.deleters[a], self.need_pos[a]), (self.adders[a], self.need_neg[a])):
                if not breakers or not needers:
                    continue
                breaking, needing = set(breakers) & ops_t.keys(), set(needers) & ops_t.keys()
                y: int | None = None
                for j in sorted(breaking | needing):
                    if j in needing and y is not None:
                        clauses.append([-ops_t[j], -y])
                    if j in breaking and j < max(needing, default=-1):
                        y2 = self._new()
                        clauses.append([-ops_t[j], y2])
                        if y is not None:
                            clauses.append([-y, y2])
                        y = y2
        return clauses

    def _forbid(self, ops_t: dict[int, int], xs: list[int], ys: list[int]) -> list[list[int]]:
        """No ``x`` of ``xs`` with a different ``y`` of ``ys`` (linear with two auxiliaries)."""
        if not ys or (len(xs) == 1 and ys == xs):
            return []
        both = set(xs) & set(ys)
        if len(xs) * len(ys) <= 24:
            return [[-ops_t[x], -ops_t[y]] for x in xs for y in ys
                    if x != y and not (x in both and y in both and y < x)]
        x0 = [x for x in xs if x not in both]
        y0 = [y for y in ys if y not in both]
        out: list[list[int]] = []
        if x0 and (y0 or both):
            z = self._new()
            out += [[-ops_t[x], z] for x in x0]
            out += [[-z, -ops_t[y]] for y in y0 + sorted(both)]
        if both:
            if y0:
                z = self._new()
                out += [[-ops_t[b], z] for b in both]
                out += [[-z, -ops_t[y]] for y in y0]
            out += self._amo([ops_t[b] for b in sorted(both)])
        return out

    def enable_loopfree(self) -> None:
        """Add the loop-free path constraints (under ``λ``) for every step so far and to come."""
        if self.lam is not None:
            return
        start = time.perf_counter()
        self.lam = self._new()
        clauses: list[list[int]] = []
        for t in range(1, self.horizon + 1):
            clauses += self._distinct_from_earlier(t)
        self._add(clauses)
        self.seconds_encoding += time.perf_counter() - start

    def _distinct_from_earlier(self, t: int) -> list[list[int]]:
        """Under ``λ``: the state at ``t`` differs from every earlier state."""
        clauses: list[list[int]] = []
        for i in range(t):
            diff = [-self.lam]
            for a in range(len(self.task.atoms)):
                x, y = self.atom(a, i), self.atom(a, t)
                if x == y:
                    continue
                if x == -y:  # one constant true, the other constant false
                    diff = []
                    break
                d = self._new()
                clauses += [[-d, x, y], [-d, -x, -y]]
                diff.append(d)
            if diff:
                clauses.append(diff)
        return clauses

    def _landmark_step(self, t: int, ops_t: dict[int, int]) -> list[list[int]]:
        """``occ_i`` (landmark ``i`` occurred before ``t + 1``) and ``repeat_t`` (step ``t`` is not
        the first occurrence of a landmark): with one operator per step and ``k`` disjoint
        landmarks, a plan of ``T`` steps has exactly ``T - k`` such steps."""
        clauses: list[list[int]] = []
        rep = self._new()
        self.repeat.append(rep)
        mark = self._new()
        clauses.append([-mark] + [ops_t[j] for j in self.landmark_union if j in ops_t])
        clauses.append([mark, rep])
        for i, lm in enumerate(self.landmarks.disjoint):  # type: ignore[union-attr]
            before, after = self.occ[i][t], self._new()
            self.occ[i].append(after)
            here = [ops_t[j] for j in lm if j in ops_t]
            clauses.append([-before, after])
            clauses += [[-o, after] for o in here]
            clauses.append([-after, before] + here)
            clauses += [[-o, -before, rep] for o in here]
        return clauses

    # --- goal and landmarks ----------------------------------------------------------------
    def goal_literal(self, horizon: int) -> int:
        """The assumption that activates the goal (and the landmark constraints) at ``horizon``."""
        if horizon in self.goal_lits:
            return self.goal_lits[horizon]
        start = time.perf_counter()
        g = self._new()
        self.goal_lits[horizon] = g
        clauses = [[-g, self.atom(a, horizon)] for a in self.task.goal_pos]
        clauses += [[-g, -self.atom(a, horizon)] for a in self.task.goal_neg]
        if self.counting:
            disjoint = set(self.landmarks.disjoint)
            clauses += [[-g, occ[horizon]] for occ in self.occ]
            for lm in self.landmarks.sets:
                if lm not in disjoint:
                    clauses.append([-g] + [ops[j] for ops in self.op_vars[:horizon] for j in lm if j in ops])
            slack = horizon - self.landmarks.bound
            repeat = self.repeat[:horizon]
            if slack < 0:
                clauses.append([-g])
            elif slack == 0:
                clauses += [[-g, -x] for x in repeat]
            elif slack < len(repeat):
                enc = CardEnc.atmost(lits=repeat, bound=slack, top_id=self.top,
                                     encoding=EncType.seqcounter)
                self.top = max(self.top, enc.nv)
                clauses += [[-g] + list(c) for c in enc.clauses]
        self._add(clauses)
        self.seconds_encoding += time.perf_counter() - start
        return g

    def refute(self, horizon: int) -> None:
        """Record that the goal is unreachable at ``horizon`` (frees its activation literal)."""
        g = self.goal_lits.get(horizon)
        if g is not None:
            self.solver.add_clause([-g])

    # --- solving -----------------------------------------------------------------------------
    def solve(self, assumptions: list[int], deadline: float | None) -> bool | None:
        """Satisfiable, unsatisfiable, or None when the deadline passed first (``SolverCalls.solve``)."""
        return self.calls.solve(assumptions, deadline)

    def solve_budget(self, assumptions: list[int], deadline: float | None, conflicts: int) -> bool | None:
        """As ``solve``, but None also when ``conflicts`` conflicts pass first (``SolverCalls.solve_budget``)."""
        return self.calls.solve_budget(assumptions, deadline, conflicts)

    @property
    def seconds_solving(self) -> float:
        """Seconds spent in the solver's calls."""
        return self.calls.seconds

    def plan_steps(self, horizon: int | None = None) -> list[list[int]]:
        """The operators taken at each step of the last model up to ``horizon`` (default: all),
        as indices into ``task.operators``."""
        model = self.solver.get_model()
        if model is None:
            raise BackendError("no model to read a plan from")
        true = {v for v in model if v > 0}
        return [sorted(j for j, v in ops.items() if v in true) for ops in self.op_vars[:horizon]]

    def state_at(self, t: int) -> frozenset[int]:
        """The atoms true at step ``t`` in the last model."""
        model = self.solver.get_model()
        true = {v for v in model if v > 0} | {self.true}
        return frozenset(a for a in range(len(self.task.atoms)) if self.atom(a, t) in true)

    def size(self) -> tuple[int, int]:
        """Variables and clauses of the formula."""
        return self.solver.nof_vars(), self.solver.nof_clauses()

    def close(self) -> None:
        """Free the solver."""
        self.solver.delete()

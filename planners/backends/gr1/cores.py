"""Minimal unrealizable cores: the system obligations that together make a GR(1) game lost.

An *element* is one obligation of the system: a ``Goal`` (SYS_LIVENESS), a ``Guarantee``
(SYS_TRANS), the precondition of a ``SYS`` action (its SYS_INIT and law-4 SYS_TRANS parts; when
dropped, only its domain guard ``PRE* / PRE`` remains, so no strategy wins by overflow), and, for
a Slugs file, each line of SYS_INIT, SYS_TRANS and SYS_LIVENESS. Every environment part (ADLnE's
``Init``, the effects, ``Assume``, ``Fairness``; Slugs' ENV sections) is always kept. Dropping an
element only weakens the system's obligations, so realizability is monotone: a superset of an
unrealizable set is unrealizable, a subset of a realizable set is realizable. A *core* is an
unrealizable set every proper subset of which is realizable (it is enough to drop one element).

Search. One core: QuickXplain (U. Junker, "QuickXplain: preferred explanations and relaxations
for over-constrained problems", AAAI 2004), which needs O(k log(n/k)) checks for a core of k of n
elements and prefers the elements listed first (goals and guarantees before preconditions).
Every minimal core (as Spectra's Punch): MARCO (M. H. Liffiton, A. Previti, A. Malik, J.
Marques-Silva, "Fast, flexible MUS enumeration", Constraints 21(2), 2016), with the map of
explored subsets in a SAT solver (``python-sat``): a maximal unexplored seed is either
unrealizable (shrunk to a core by QuickXplain; its supersets blocked) or realizable (grown to a
maximal realizable set; its subsets blocked). The baseline is Slugs'
``tools/findMinimalUnrealizableCore.py``: drop one element at a time, one full solve each.

Reuse between checks (``CoreSearch``). The game is encoded once and every part's BDD computed
once; the game of a subset is the encoded one with its system parts replaced
(``dataclasses.replace``). The winning region only grows when obligations are dropped
(``W(T) <= W(S)`` for ``S <= T``), so the outer greatest fixpoint of a check starts from the
intersection of the winning regions (or the over-approximations where a check stopped early)
of the subsets already checked, not from every state; and an answer implied by monotonicity
from an earlier check costs nothing.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any, Callable, Iterable, Sequence

from adlne.conditions import source_line
from adlne.expr import TRUE, Cmp, Const, Formula, Implies, Var, prime
from adlne.gr1spec import GR1Spec, Part
from adlne.limits import Deadline
from adlne.translate_gr1 import action_variable_names
from planners.base import Obligation
from planners.bdd.manager import Manager

from .arena import Game, Stats, build_game, short_text

from .game import solve_game

if TYPE_CHECKING:
    from adlne.model import Model


@dataclass(frozen=True)
class Element:
    """One system obligation a core may contain: the parts of the specification it owns.

    ``relaxed_init`` / ``relaxed_trans`` stand in for its SYS_INIT / SYS_TRANS parts when it is
    dropped (a precondition leaves its domain guard); other elements leave nothing.
    """

    obligation: Obligation
    sys_init: tuple[int, ...] = ()
    sys_trans: tuple[int, ...] = ()
    sys_liveness: tuple[int, ...] = ()
    relaxed_init: tuple[Formula, ...] = ()
    relaxed_trans: tuple[Formula, ...] = ()


def _obligation(kind: str, formula: Formula, pos: Any, name: str = "") -> Obligation:
    return Obligation(kind, short_text(formula, 160), pos.file, pos.line, pos.col, name,
                      source_line(pos).strip())


def model_elements(model: Model, spec: GR1Spec) -> tuple[Element, ...]:
    """The elements of an ADLnE model translated by ``to_gr1``: Goals, Guarantees, then preconditions.

    A precondition that is ``TRUE`` (or a Guarantee that is) constrains nothing and is left out.
    """
    acts = action_variable_names(model)
    init_of = {p.origin: k for k, p in enumerate(spec.sys_init)}
    trans_of: dict[str, int] = {p.origin: k for k, p in enumerate(spec.sys_trans)}
    out: list[Element] = [Element(_obligation("Goal", g.formula, g.pos), sys_liveness=(k,))
                          for k, g in enumerate(model.goals)]
    n_law4 = sum(1 for p in spec.sys_trans if p.origin.startswith("law 4:"))
    for k, c in enumerate(model.guarantees):
        index = n_law4 + k
        assert spec.sys_trans[index].formula is c.formula, "to_gr1 lists the guarantees after law 4"
        if c.formula != TRUE:
            out.append(Element(_obligation("Guarantee", c.formula, c.pos,
                                           "" if c.origin == "Guarantee" else c.origin),
                               sys_trans=(index,)))
    for tag in model.sys_tags:
        var = acts[tag]
        for a in model.actions_of(tag):
            if a.pre == TRUE:
                continue
            i = init_of[f"settled point 1: {var} = {a.number} -> PRE*({a.name})"]
            t = trans_of[f"law 4: {var}' = {a.number} -> PRE*({a.name})'"]
            now, nxt = Cmp("=", Var(var), Const(a.number)), Cmp("=", Var(var, True), Const(a.number))
            guard = a.domain_guard
            pos = a.precondition[0].pos if a.precondition else a.pos
            out.append(Element(_obligation("Precondition", a.pre, pos, a.name), sys_init=(i,), sys_trans=(t,),
                               relaxed_init=() if guard == TRUE else (Implies(now, guard),),
                               relaxed_trans=() if guard == TRUE else (Implies(nxt, prime(guard)),)))
    return tuple(out)


def spec_elements(spec: GR1Spec) -> tuple[Element, ...]:
    """The elements of a Slugs specification: each SYS_LIVENESS, SYS_TRANS and SYS_INIT line."""
    def name(p: Part) -> str:       # a part without a source line is named by its origin
        return p.origin if p.pos.line <= 0 else ""

    out: list[Element] = []
    out += [Element(_obligation("SYS_LIVENESS", p.formula, p.pos, name(p)), sys_liveness=(k,))
            for k, p in enumerate(spec.sys_liveness)]
    out += [Element(_obligation("SYS_TRANS", p.formula, p.pos, name(p)), sys_trans=(k,))
            for k, p in enumerate(spec.sys_trans) if p.formula != TRUE]
    out += [Element(_obligation("SYS_INIT", p.formula, p.pos, name(p)), sys_init=(k,))
            for k, p in enumerate(spec.sys_init) if p.formula != TRUE]
    return tuple(out)


def _owned(elements: Sequence[Element]) -> tuple[set[int], set[int], set[int]]:
    init, trans, live = set(), set(), set()
    for e in elements:
        init.update(e.sys_init)
        trans.update(e.sys_trans)
        live.update(e.sys_liveness)
    return init, trans, live


def restricted_spec(spec: GR1Spec, elements: Sequence[Element], keep: Iterable[int]) -> GR1Spec:
    """The specification with only the elements ``keep`` (indices into ``elements``) as obligations.

    Parts no element owns stay; a dropped element leaves its relaxed parts. This is the
    restriction as a file would write it: the baseline solves it from scratch, tests hand it
    to the explicit-state solver.
    """
    kept = set(keep)
    own_init, own_trans, own_live = _owned(elements)
    init = [p for k, p in enumerate(spec.sys_init) if k not in own_init]
    trans = [p for k, p in enumerate(spec.sys_trans) if k not in own_trans]
    live = [p for k, p in enumerate(spec.sys_liveness) if k not in own_live]
    for n, e in enumerate(elements):
        if n in kept:
            init += [spec.sys_init[k] for k in e.sys_init]
            trans += [spec.sys_trans[k] for k in e.sys_trans]
            live += [spec.sys_liveness[k] for k in e.sys_liveness]
        else:
            init += [Part(f, "relaxed") for f in e.relaxed_init]
            trans += [Part(f, "relaxed") for f in e.relaxed_trans]
    return replace(spec, sys_init=tuple(init), sys_trans=tuple(trans), sys_liveness=tuple(live))


def fresh_realizable(spec: GR1Spec, deadline: Deadline | None = None, bdd: str = "cudd",
                     reorder: str = "warmup", heuristic_order: bool = True) -> bool:
    """Realizability by one full solve from scratch (new manager, encoding, fixpoint): the baseline's check."""
    mgr = Manager(bdd, reorder)
    game = build_game(spec, mgr, heuristic_order)
    return solve_game(game, Stats(), deadline or Deadline.never(), stop_early=True).realizable


class SubGames:
    """One encoded game and the BDD of every system part, to make the game of any subset of elements."""

    def __init__(self, spec: GR1Spec, elements: Sequence[Element], mgr: Manager,
                 heuristic_order: bool = True, keep_cache: bool = False):
        """``keep_cache``: keep the encoding's sub-formula BDDs for a caller that encodes the parts again."""
        self.spec = spec
        self.elements = tuple(elements)
        self.game = game = build_game(spec, mgr, heuristic_order)
        enc = game.enc
        next_out = set(enc.next_outputs)
        own_init, own_trans, own_live = _owned(self.elements)

        def reads_next_output(u: Any) -> bool:
            return bool(mgr.support(u) & next_out)

        # the parts no element owns, and the domains: always there
        self._base_init = enc.domains(enc.outputs, False)
        self._base_out = enc.domains(enc.outputs, True)
        self._base_in = mgr.true
        for k, p in enumerate(spec.sys_init):
            if k not in own_init:
                self._base_init &= enc.formula(p.formula)
        for k, p in enumerate(spec.sys_trans):
            if k not in own_trans:
                u = enc.formula(p.formula)
                if reads_next_output(u):
                    self._base_out &= u
                else:
                    self._base_in &= u
        self._base_goals = tuple((enc.formula(p.formula), p) for k, p in enumerate(spec.sys_liveness)
                                 if k not in own_live)
        # per element: (init, trans reading next outputs, other trans, goals) when kept and when dropped
        self._kept: list[tuple[Any, Any, Any, tuple[tuple[Any, Part], ...]]] = []
        self._dropped: list[tuple[Any, Any, Any]] = []
        for e in self.elements:
            self._kept.append(self._conj(enc, [spec.sys_init[k].formula for k in e.sys_init],
                                         [spec.sys_trans[k].formula for k in e.sys_trans], reads_next_output)
                              + (tuple((enc.formula(spec.sys_liveness[k].formula), spec.sys_liveness[k])
                                       for k in e.sys_liveness),))
            self._dropped.append(self._conj(enc, list(e.relaxed_init), list(e.relaxed_trans), reads_next_output))
        if not keep_cache:
            enc.clear_cache()
        self._safe: dict[frozenset[int], Any] = {}

    @staticmethod
    def _conj(enc: Any, init: list[Formula], trans: list[Formula],
              reads_next_output: Callable[[Any], bool]) -> tuple[Any, Any, Any]:
        mgr = enc.mgr
        i, o, s = mgr.true, mgr.true, mgr.true
        for f in init:
            i &= enc.formula(f)
        for f in trans:
            u = enc.formula(f)
            if reads_next_output(u):
                o &= u
            else:
                s &= u
        return i, o, s

    @property
    def mgr(self) -> Manager:
        """The BDD manager."""
        return self.game.mgr

    def game_of(self, keep: frozenset[int]) -> Game:
        """The game whose system obligations are the elements ``keep`` (and every unowned part)."""
        g = self.game
        mgr = g.mgr
        init, out, inner = self._base_init, self._base_out, self._base_in
        goals = list(self._base_goals)
        for n in range(len(self.elements)):
            if n in keep:
                i, o, s, gs = self._kept[n]
                goals.extend(gs)
            else:
                i, o, s = self._dropped[n]
            init &= i
            out &= o
            inner &= s
        key = frozenset(n if n in keep else -n - 1 for n in range(len(self.elements))
                        if (self._kept[n] if n in keep else self._dropped[n])[2] != mgr.true)
        safe = self._safe.get(key)
        if safe is None:
            safe = self._safe[key] = mgr.or_forall(g.not_rho_e, inner, g.enc.next_inputs)
        rho_s = out & inner
        ordered = sorted(goals, key=lambda gp: self._goal_rank(gp[1]))
        goal_bdds = tuple(u for u, _ in ordered) or (mgr.true,)
        names = tuple(f"Goal {k + 1}: {short_text(p.formula)}" + (f" ({p.origin})" if p.origin else "")
                      for k, (_, p) in enumerate(ordered)) or ("Goal: TRUE",)
        return replace(g, rho_s=rho_s, not_rho_s=~rho_s, rho_s_out=out, safe_pre=safe,
                       mirror=(mgr.swap(out, g.enc.prime_pairs), g.mirror[1]),
                       theta_s=init,
                       goals=goal_bdds, goal_names=names)

    def goal_keys(self, keep: frozenset[int]) -> tuple[int, ...]:
        """Which goals the game of ``keep`` has, in its order (SYS_LIVENESS indices; -1: the default TRUE)."""
        ranks = [self._goal_rank(p) for _, p in self._base_goals]
        for n in keep:
            ranks += [self._goal_rank(p) for _, p in self._kept[n][3]]
        return tuple(sorted(ranks)) or (-1,)

    def element_init(self, n: int) -> Any:
        """The SYS_INIT parts of element ``n`` (kept), one BDD."""
        return self._kept[n][0]

    def element_trans(self, n: int) -> Any:
        """The SYS_TRANS parts of element ``n`` (kept), one BDD."""
        return self._kept[n][1] & self._kept[n][2]

    def base_init(self) -> Any:
        """The SYS_INIT parts no element owns, with the output domains."""
        return self._base_init

    def base_trans(self, keep: frozenset[int]) -> Any:
        """The SYS_TRANS parts no element owns (with the next output domains) and the relaxed parts
        of the elements not in ``keep``."""
        u = self._base_out & self._base_in
        for n in range(len(self.elements)):
            if n not in keep:
                u &= self._dropped[n][1] & self._dropped[n][2]
        return u

    def _goal_rank(self, p: Part) -> int:
        for k, q in enumerate(self.spec.sys_liveness):
            if q is p:
                return k
        return len(self.spec.sys_liveness)


MAX_REGIONS = 128   # regions kept for warm starts (the most recent; any subset of them is sound)


@dataclass
class CoreSearch:
    """Realizability of subsets of elements on one encoding, with the answers and regions of earlier checks."""

    games: SubGames
    deadline: Deadline = field(default_factory=Deadline.never)
    stats: Stats = field(default_factory=Stats)
    checks: int = 0            # fixpoint solves run
    answered: int = 0          # questions asked (solved, or implied by an earlier answer)
    reuse: bool = True         # start from earlier regions (False: every check from every state)
    _unrealizable: list[frozenset[int]] = field(default_factory=list)
    _realizable: list[frozenset[int]] = field(default_factory=list)
    _regions: list[tuple[frozenset[int], Any]] = field(default_factory=list)
    # unrealizable checks: (set, the Z start it used, its goal keys, its Y per round and goal)
    _records: list[tuple[frozenset[int], Any, tuple[int, ...], list[list[Any]]]] = field(default_factory=list)

    @property
    def size(self) -> int:
        """Number of elements."""
        return len(self.games.elements)

    def unrealizable(self, keep: Iterable[int]) -> bool:
        """True when the game with only the elements ``keep`` is unrealizable."""
        s = frozenset(keep)
        self.answered += 1
        if any(u <= s for u in self._unrealizable):
            return True
        if any(s <= r for r in self._realizable):
            return False
        self.deadline.check("extracting a core")
        game = self.games.game_of(s)
        start, hints = self._warm_start(s) if self.reuse else (None, None)
        record: list[list[Any]] = []
        fix = solve_game(game, self.stats, self.deadline, recycle=True, stop_early=True, start=start,
                         hints=hints, record=record if self.reuse else None)
        self.checks += 1
        if self.reuse:
            self._regions = self._regions[-(MAX_REGIONS - 1):] + [(s, fix.winning)]
        if fix.realizable:
            self._realizable = [r for r in self._realizable if not r <= s] + [s]
            return False
        self._unrealizable = [u for u in self._unrealizable if not s <= u] + [s]
        if self.reuse:
            self._records.append((s, start, self.games.goal_keys(s), record))
        return True

    def _warm_start(self, s: frozenset[int]) -> tuple[Any, Any]:
        """Where the check of ``s`` starts: ``Z`` and, per round and goal, a set below ``Y``.

        ``Z``: the intersection of the regions of the subsets of ``s`` checked so far (each
        contains its winning region, which contains that of ``s``). ``Y``: those of the closest
        unrealizable superset ``T`` checked so far, round by round: with more obligations and a
        start inside that of ``s``, each of its iterates lies inside the one of ``s`` (the
        incremental GR(1) of Firman, Maoz and Ringert). For that, ``T``'s start joins ``s``'s.
        """
        start = None
        for sub, region in self._regions:
            if sub <= s:
                start = region if start is None else start & region
        supersets = [r for r in self._records if s <= r[0]]
        if not supersets:
            return start, None
        t, t_start, t_keys, t_record = min(supersets, key=lambda r: len(r[0]))
        if start is not None:
            start = None if t_start is None else start | t_start
        where = {k: i for i, k in enumerate(t_keys)}
        keys = self.games.goal_keys(s)
        hints = [[rnd[where[k]] if k in where and where[k] < len(rnd) else None for k in keys]
                 for rnd in t_record]
        return start, hints


def quickxplain(search: CoreSearch, candidates: Sequence[int],
                background: frozenset[int] = frozenset()) -> frozenset[int] | None:
    """A minimal subset ``X`` of ``candidates`` with ``background | X`` unrealizable (None: none is).

    Junker's QuickXplain: elements listed first are preferred, so the core keeps them where it can.
    """
    if not search.unrealizable(background | frozenset(candidates)):
        return None
    if not candidates or search.unrealizable(background):
        return frozenset()
    return _qx(search, background, False, list(candidates))


def _qx(search: CoreSearch, b: frozenset[int], has_delta: bool, c: Sequence[int]) -> frozenset[int]:
    """Junker's QX: the part of ``c`` that ``b`` needs (``has_delta``: ``b`` grew since the last check)."""
    if has_delta and search.unrealizable(b):
        return frozenset()
    if len(c) == 1:
        return frozenset(c)
    k = len(c) // 2
    c1, c2 = c[:k], c[k:]
    d2 = _qx(search, b | frozenset(c1), True, c2)
    d1 = _qx(search, b | d2, bool(d2), c1)
    return d1 | d2


def deletion_core(unrealizable: Callable[[frozenset[int]], bool], n: int) -> tuple[frozenset[int], int]:
    """Slugs' way: drop each element in turn and keep it dropped when the rest stays unrealizable.

    ``unrealizable`` answers one question (the baseline passes a full solve from scratch); returns
    the core and the number of questions asked.
    """
    keep = set(range(n))
    asked = 0
    for k in range(n):
        asked += 1
        if unrealizable(frozenset(keep - {k})):
            keep.discard(k)
    return frozenset(keep), asked


@dataclass(frozen=True)
class CoreResult:
    """Cores found (each a sorted tuple of element indices) and what the search cost."""

    cores: tuple[tuple[int, ...], ...]
    complete: bool          # every minimal core was found (always True for one core)
    checks: int
    answered: int
    seconds: float


def find_cores(search: CoreSearch, limit: int = 1) -> CoreResult:
    """One core (``limit == 1``, QuickXplain) or up to ``limit`` minimal cores (MARCO), smallest first."""
    start = time.perf_counter()
    n = search.size
    order = list(range(n))
    if limit <= 1:
        core = quickxplain(search, order)
        cores = () if core is None else (tuple(sorted(core)),)
        return CoreResult(cores, True, search.checks, search.answered, time.perf_counter() - start)
    found, complete = _marco(search, order, limit)
    found.sort(key=lambda c: (len(c), c))
    return CoreResult(tuple(found), complete, search.checks, search.answered, time.perf_counter() - start)


def _marco(search: CoreSearch, order: list[int], limit: int) -> tuple[list[tuple[int, ...]], bool]:
    from pysat.solvers import Solver

    n = len(order)
    found: list[tuple[int, ...]] = []
    with Solver(name="m22") as explored:
        explored.set_phases([k + 1 for k in range(n)])   # maximal seeds first
        while True:
            search.deadline.check("enumerating cores")
            if not explored.solve():
                return found, True
            if len(found) >= limit:
                return found, False
            model = explored.get_model() or []
            seed = frozenset(k for k in range(n) if k < len(model) and model[k] > 0)
            if search.unrealizable(seed):
                core = quickxplain(search, [k for k in order if k in seed])
                assert core is not None
                found.append(tuple(sorted(core)))
                if not core:
                    return found, True        # unrealizable without any obligation: the only core
                explored.add_clause([-(k + 1) for k in core])
            else:
                grown = set(seed)
                for k in order:
                    if k not in grown and not search.unrealizable(grown | {k}):
                        grown.add(k)
                rest = [k + 1 for k in range(n) if k not in grown]
                if not rest:
                    return found, True        # every element together is realizable
                explored.add_clause(rest)

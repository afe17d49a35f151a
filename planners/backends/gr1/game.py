"""The GR(1) game on BDDs: controllable predecessor and the Piterman-Pnueli-Sa'ar fixpoint.

Reference: R. Bloem, B. Jobstmann, N. Piterman, A. Pnueli, Y. Sa'ar, "Synthesis of Reactive(1)
designs", Journal of Computer and System Sciences 78(3):911-938, 2012 (the three-nested
fixpoint, section 4 and its strategy, section 5). Heuristics after E. Firman, S. Maoz and
J. O. Ringert, "Performance heuristics for GR(1) synthesis and related algorithms", Acta
Informatica 57:37-79, 2020 (early fixpoint detection, fixpoint recycling, early
unrealizability).

Turn model (Mealy, as Slugs): a state is a valuation of every input and output; from it the
environment picks next inputs allowed by ``rho_e`` and then the system, having seen them, picks
next outputs allowed by ``rho_s``. The controllable predecessor of a set of transitions ``T`` is

    cpre(T) = forall x'. (rho_e -> exists y'. rho_s & T)

computed as one relational product: ``and_exists(rho_s, T, y')`` then
``or_forall(~rho_e, ., x')``. Liveness formulas may mention next values (as in Slugs), so the
fixpoint is written over transitions:

    W = nu Z. AND_j mu Y. OR_i nu X. Z & cpre((J_j & Z') | Y' | (X' & ~A_i))

with goals ``J_j`` and fairness assumptions ``A_i`` (an empty list of either means ``TRUE``).
Every iterate is intersected with ``Z``: at the greatest fixpoint no iterate leaves ``Z``, so
the result is the same, and ``Y = Z`` ends a ``Y`` loop early. Recycling starts each ``X``
iteration at the ``X`` of the previous ``Z`` round (same goal, rank and assumption): the
parameters only shrink, so that start is a post-fixpoint above the new greatest fixpoint.
Initial states: realizable when for every ``x`` with ``ENV_INIT`` some ``y`` satisfies
``SYS_INIT`` and is winning; as ``Z`` only shrinks, the loop stops as soon as this fails.

Two exact rewritings keep each step small. The SYS_TRANS parts that read no next output
(``G``) leave ``exists y'`` and, as ``forall x'`` distributes over ``&``, become one
precomputed set ``forall x'. rho_e -> G``. And where a goal and an assumption read only the
current state, the step splits by cases on it so that every target is a set of next states
(``solve_game``); that inner loop runs alternately on the relations and on their mirror
images (current and next bits exchanged), so its iterates are never renamed.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Sequence

from adlne.limits import Deadline

from .arena import Game, Stats
from .layers import LayerView, Layers, LazyTargets, MirroredPaths, SplitTargets, applies, mirrored_attractor
from .reach import restricted


#: ``_wait_fixpoint`` looks for its end across forms in this many first iterates only (dynamic
#: navigation's 57 waiting fixpoints all end by the 4th; the grid's run about 100).
EARLY_END_CHECKS = 6


@dataclass(frozen=True)
class SysFixpoint:
    """The system's winning region and the iterates a strategy needs (from the last ``Z`` round)."""

    winning: Any
    realizable: bool
    complete: bool                        # False when the loop stopped on a lost initial state
    paths: tuple[tuple[tuple[Any, Any], ...], ...]  # per goal, per (rank, assumption): (progress, all) targets
                                                    # (with ``moves``: world.py's targets, over worlds and next worlds;
                                                    # layers.SplitTargets / LazyTargets: built when read)
    ranks: tuple[Sequence[Any], ...]       # per goal: Y_1 <= Y_2 <= ... (attractor layers; layers.LayerView)
    moves: Any = None   # world.py: a call giving, per goal, the strategy already determinized (else None)


@dataclass(frozen=True)
class _Round:
    """What one ``Z`` round shares: ``Z`` and ``Z & safe_pre`` (``zs``), for state goals ``Z & cpre(Z')``
    (``cz``), each also primed (``zp``, ``zsp``, ``czp``), and the primed goals and assumptions.

    Every set the inner loops need in both forms is renamed here once per round (or once per
    rank, in ``_rank``): a renaming costs about as much as a ``cpre``.
    """

    z: Any
    zp: Any
    zs: Any
    zsp: Any
    cz: Any
    czp: Any
    goals_p: tuple[Any, ...]
    fairness_p: tuple[Any, ...]
    memo: dict[tuple[Any, ...], Any] = field(default_factory=dict)

    def once(self, key: tuple[Any, ...], make: Any) -> Any:
        """``make()``, computed once per round: the split form's sets that depend on the round, a
        goal and an assumption only, not on the rank (``J & cz``, ``Z & safe_pre & ~J & ~A``)."""
        got = self.memo.get(key)
        if got is None:
            got = self.memo[key] = make()
        return got


class _Recycler:
    """Fixpoint recycling (Firman, Maoz and Ringert 2020): each ``nu X`` starts at the previous round's ``X``.

    The parameters ``Z`` and ``Y`` only shrink from one ``Z`` round to the next, so the ``X`` of
    the same goal, rank and assumption in the previous round is a post-fixpoint above the new
    greatest fixpoint; beyond the ranks the previous round had, its last ``X`` serves when that
    round's ``Y`` loop converged naturally (not cut short at ``Y = Z``).
    """

    def __init__(self, enabled: bool):
        self.enabled = enabled
        self.previous: dict[tuple[int, int], list[Any]] = {}
        self.current: dict[tuple[int, int], list[Any]] = {}
        self.converged: dict[int, bool] = {}

    def start(self, z: Any, j: int, i: int, rank: int) -> Any:
        """Where ``nu X`` for goal ``j``, assumption ``i`` and this rank starts: ``z`` or a recycled ``X``
        (``z`` is ``Z'`` where the split form records ``X'``: each ``(j, i)`` keeps one form in every round)."""
        old = self.previous.get((j, i)) if self.enabled else None
        if old and (rank < len(old) or self.converged.get(j)):
            return z & old[min(rank, len(old) - 1)]
        return z

    def record(self, j: int, i: int, x: Any) -> None:
        """The ``X`` (or ``X'``) of the current rank."""
        self.current.setdefault((j, i), []).append(x)

    def end_attractor(self, j: int, assumptions: int, natural: bool) -> None:
        """The ``Y`` loop of goal ``j`` ended; a natural end repeated its last rank, which is dropped."""
        self.converged[j] = natural
        if natural:
            for i in range(assumptions):
                self.current[(j, i)].pop()

    def next_round(self) -> None:
        """The ``Z`` round ended: its iterates are the next round's starts."""
        self.previous, self.current = self.current, {}


def solve_game(game: Game, stats: Stats, deadline: Deadline, recycle: bool = True,
               stop_early: bool = True, start: Any = None, hints: Any = None,
               record: list[list[Any]] | None = None, targets: bool = True,
               fair: Any = None, reachable: bool = False) -> SysFixpoint:
    """``W = nu Z. AND_j mu Y. OR_i nu X. Z & cpre((J_j & Z') | Y' | (X' & ~A_i))`` (Bloem et al. 2012, section 4).

    ``Z`` starts at the safety region ``nu Z. Z & cpre(Z')`` (``_safety_region``), which
    contains ``W``: the states where safety alone is lost never cost a round of the full
    fixpoint. Early detection ends a ``Y`` loop at ``Y = Z``; recycling starts every ``X``
    from the last round (``_Recycler``); as ``Z`` only shrinks, the loop stops as soon as an
    initial state is lost (unless ``stop_early`` is False: the whole winning region is wanted).

    For core extraction (issue 14): ``start`` (default: the safety region) is where ``Z``
    begins; any set that contains the winning region gives the same result. ``hints[r][j]``
    starts the least fixpoint ``Y`` of goal ``j`` in round ``r`` above ``FALSE`` (any set below
    that round's ``Y`` gives the same result), and ``record`` receives each round's ``Y`` per
    goal. With hints the attractor layers no longer start at the goal, so they serve
    realizability only. A given ``start``, hints or a record keep the rounds as they were
    (``Z`` starts at ``start`` or every state), so recorded rounds and hints line up. Without
    ``targets`` the strategy's targets (sets of transitions, the largest sets here) are not built.

    ``fair`` (``fair.FairGroups``, issue 13): the fair outcomes' predecessor joins each ``Y``
    step; the confirming round is never skipped then (the fair predecessor reads ``Z``).

    The BDD manager's reordering warm-up ends with the fixpoint (``Manager.end_warmup``): it
    counts the fixpoint's products, and one shorter than its 200 left sifting on through the
    strategy's (switching case 9: strategy 1.0 s, or 6.8-7.5 s when the warm-up's time budget
    was not spent before the fixpoint ended).

    ``reachable`` (twelfth round): the game is first cut to the states reachable from the initial
    states (``reach.py``: the same answer, winning initial states and strategy from them; the
    winning region becomes ``W & R``); not with a ``start``, hints, a record or ``fair``.
    """
    if reachable and start is None and hints is None and record is None and fair is None:
        game, stats.reachable = restricted(game, deadline)
    try:
        return _solve_game(game, stats, deadline, recycle, stop_early, start, hints, record, targets, fair)
    finally:
        game.mgr.end_warmup()


def _solve_game(game: Game, stats: Stats, deadline: Deadline, recycle: bool, stop_early: bool, start: Any,
                hints: Any, record: list[list[Any]] | None, targets: bool, fair: Any) -> SysFixpoint:
    """``solve_game``'s fixpoint."""
    recycler = _Recycler(recycle)
    state_goals = any(not _reads_next(game, g) for g in game.goals)
    if start is not None:
        z = game.dom & start
    elif hints is None and record is None:
        z = _safety_region(game, stats, deadline)
    else:
        z = game.dom
    primed = (tuple(game.prime(g) for g in game.goals), tuple(game.prime(a) for a in game.fairness))
    confirm = _confirmable(game) and hints is None and fair is None
    round_no = 0
    cz = None
    while True:
        stats.z += 1
        deadline.progress("gr1 fixpoint (Z iterations)", stats.z, None)
        rnd = _start_round(game, z, state_goals or fair is not None, primed, stats, cz)
        new_z = z
        paths: list[tuple[tuple[Any, Any, Any], ...]] = []
        ranks: list[tuple[Any, ...]] = []
        if record is not None:
            record.append([])
        for j in range(len(game.goals)):
            y0 = _hint(hints, round_no, j)
            y, paths_j, ranks_j = _attractor(game, rnd, j, recycler, stats, deadline,
                                             game.mgr.false if y0 is None else y0 & z, fair)
            new_z &= y
            if record is not None:
                record[-1].append(y)
            if stop_early and not game.initial_ok(new_z):
                return SysFixpoint(new_z, False, False, (), ())
            paths.append(paths_j)
            ranks.append(ranks_j)
        recycler.next_round()
        round_no += 1
        cz = None
        if new_z != z and confirm:
            cz, same = _next_round_is_same(game, rnd, new_z, stats)
            if same:
                z = new_z
        if new_z == z:
            built = _targets(game, paths, game.prime(z)) if targets else ()
            return SysFixpoint(z, game.initial_ok(z), True, built, tuple(ranks))
        z = new_z


def _confirmable(game: Game) -> bool:
    """One goal, and it and every assumption read the current state only (see ``_next_round_is_same``)."""
    return len(game.goals) == 1 and not any(_reads_next(game, u) for u in game.goals + game.fairness)


def _next_round_is_same(game: Game, rnd: _Round, new_z: Any, stats: Stats) -> tuple[Any, bool]:
    """Whether the round from ``new_z`` would repeat the one just done, and its ``Z & cpre(Z')``.

    With one goal ``J`` and the split (current-state) form, every iterate of the round lies in
    its result ``new_z``, and only the goal's moves reach beyond it: from ``J & cz`` into
    ``Z'``. When ``J & cz`` can still force into ``new_z'``, the next round's sets ``J & cz``,
    ``cpre(Y') & Z & safe_pre`` and (by induction on the ranks, as each ``X`` of this round is a
    fixpoint of the next round's step inside ``new_z``, and the next round's greatest fixpoint
    lies below this one's) every ``X`` and ``Y`` equal this round's, so it would return
    ``new_z``: the confirming round is skipped (its goal targets are rebuilt inside ``new_z``).
    The set computed for the check is the next round's ``cz`` when the test fails.
    """
    cz = game.cpre_within(game.prime(new_z), new_z & game.safe_pre, stats)
    return cz, (game.goals[0] & rnd.cz & ~cz) == game.mgr.false


def _safety_region(game: Game, stats: Stats, deadline: Deadline) -> Any:
    """``nu Z. Z & cpre(Z')``: where the system can keep both safety parts forever (it contains ``W``)."""
    z = game.dom
    while True:
        stats.z += 1
        deadline.progress("gr1 fixpoint (safety iterations)", stats.z, None)
        nz = game.cpre_within(game.prime(z), z & game.safe_pre, stats)
        if nz == z:
            return z
        z = nz


def _targets(game: Game, paths: list[tuple[tuple[Any, Any, Any], ...]],
             zp: Any) -> tuple[tuple[tuple[Any, Any], ...], ...]:
    """The last round's ``(progress, all)`` targets from ``(Y', X', ~A)`` (built once, not every round):
    progress reaches the goal inside ``Z`` or a lower rank, ``all`` also waits in ``X`` while ``~A``.
    Where the goal and every ``~A`` read no next output they stay parts (``layers.SplitTargets``)."""
    out: list[Any] = []
    next_out = set(game.enc.next_outputs)
    for goal, p in zip(game.goals, paths):
        if isinstance(p, MirroredPaths):             # built when read (layers.py)
            out.append(LazyTargets(goal & zp, p.layers, p.per))  # type: ignore[arg-type]
            continue
        if all(game.mgr.support(u).isdisjoint(next_out) for u in (goal, *(w for _, _, w in p if w is not None))):
            out.append(SplitTargets(goal, zp, p))   # kept as parts (strategy.positional's products)
            continue
        reach = goal & zp
        row = []
        for yp, xp, waiting in p:
            live = reach | yp
            row.append((live, live if waiting is None else live | (xp & waiting)))
        out.append(tuple(row))
    return tuple(out)


def _start_round(game: Game, z: Any, state_goals: bool, primed: tuple[tuple[Any, ...], tuple[Any, ...]],
                 stats: Stats, cz: Any = None) -> _Round:
    """The sets of one ``Z`` round (``cz`` when the previous round's check already computed it)."""
    zp = game.prime(z)
    zs = z & game.safe_pre
    if cz is None:
        cz = game.cpre_within(zp, zs, stats) if state_goals else game.mgr.false
    czp = game.prime(cz) if state_goals else cz
    return _Round(z, zp, zs, game.prime(zs), cz, czp, *primed)


def _hint(hints: Any, round_no: int, j: int) -> Any:
    """The hint for goal ``j`` in round ``round_no`` (None: start ``Y`` at ``FALSE``)."""
    if hints is None or round_no >= len(hints) or j >= len(hints[round_no]):
        return None
    return hints[round_no][j]


def _attractor(game: Game, rnd: _Round, j: int, recycler: _Recycler, stats: Stats,
               deadline: Deadline, y: Any, fair: Any = None
               ) -> tuple[Any, tuple[tuple[Any, Any, Any], ...], tuple[Any, ...]]:
    """``mu Y. OR_i nu X. ...`` for goal ``j`` from ``y`` (``FALSE``, or a hint below the fixpoint):
    the layers ``Y_1 <= Y_2 <= ...`` and each rank's targets (made without renaming where
    ``layers.applies``: ``layers.mirrored_attractor``)."""
    if applies(game, j, y, fair):
        return mirrored_attractor(game, rnd, j, stats, deadline)  # type: ignore[return-value]
    paths: list[tuple[Any, Any, Any]] = []
    ranks = Layers(game)         # each layer kept as Y' once the next rank has made it (its targets hold Y')
    while True:
        stats.y += 1
        deadline.progress("gr1 fixpoint (Y iterations)", stats.y, None)
        new_y, step_paths = _rank(game, rnd, j, y, len(ranks), recycler, stats, deadline, fair)
        if len(ranks) and step_paths:
            ranks.keep_primed(len(ranks) - 1, step_paths[0][0])
        if new_y == y:
            recycler.end_attractor(j, len(game.fairness), natural=True)
            break
        paths.extend(step_paths)
        ranks.add(new_y, False)
        y = new_y
        if y == rnd.z:                                   # early detection: Y cannot grow past Z
            recycler.end_attractor(j, len(game.fairness), natural=False)
            break
    return y, tuple(paths), LayerView(ranks, False)


def _rank(game: Game, rnd: _Round, j: int, y: Any, rank: int, recycler: _Recycler, stats: Stats,
          deadline: Deadline, groups: Any = None) -> tuple[Any, list[tuple[Any, Any, Any]]]:
    """One ``Y`` step: ``Y | OR_i nu X. ...``, with each assumption's targets ``(Y', X', ~A)``
    (``~A`` None: no waiting)."""
    goal, goal_p = game.goals[j], rnd.goals_p[j]
    yp = game.prime(y)
    live_y = None                                    # reach the goal inside Z, or a lower rank (transitions)
    by_cases = not _reads_next(game, goal)
    cy = cyp = None                                  # ~J & cpre(Y'), for the split form, and primed
    new_y = y
    step_paths: list[tuple[Any, Any, Any]] = []
    for i, fair in enumerate(game.fairness):
        split = by_cases and not _reads_next(game, fair)
        if split and cy is None:
            cy = game.cpre_within(yp, rnd.once(("not goal", j), lambda: rnd.zs & ~goal), stats)
        elif not split and live_y is None:           # mixed current and next bits: only when needed
            live_y = (goal & rnd.zp) | yp
        if fair == game.mgr.true:                    # no waiting: one cpre
            stats.x += 1
            x = rnd.once(("goal", j), lambda: (goal & rnd.cz, goal_p & rnd.czp))[0] | cy if split \
                else game.cpre_within(live_y, rnd.zs, stats)
            step_paths.append((yp, None, None))
        else:
            # the split form records X', which its targets hold anyway (a plain X kept for the next
            # round would hold a second diagram of each: dynamic navigation's one round, 54 of them)
            start = recycler.start(rnd.zp if split else rnd.z, j, i, rank)
            if split:
                if cyp is None:
                    cyp = game.prime(cy)
                fair_p = rnd.fairness_p[i]
                gcz = rnd.once(("goal", j), lambda: (goal & rnd.cz, goal_p & rnd.czp))
                fixed = (gcz[0] | (cy & fair) | y, gcz[1] | (cyp & fair_p) | yp)
                wait = rnd.once(("wait", j, i), lambda: (rnd.zs & ~goal & ~fair, rnd.zsp & ~goal_p & ~fair_p))
                first = None                     # F(Z) without a product; its rank-free part once per round
                if start is rnd.zp:
                    start = rnd.z
                    first = fixed[1] | rnd.once(("wait cz", j, i), lambda: wait[1] & rnd.czp)
                x, xp = _wait_fixpoint(game, start, fixed, wait, stats, deadline, first)
            else:
                x, xp = _wait_transitions(game, rnd, start, live_y, ~fair, stats, deadline)
            step_paths.append((yp, xp, ~fair))
        recycler.record(j, i, xp if split and fair != game.mgr.true else x)
        new_y |= x
    if groups is not None:                           # fair.py: all moves stay in Z, a fair group reaches live_y
        if live_y is None:
            live_y = (goal & rnd.zp) | yp
        new_y = groups.join_rank(game, rnd.cz, live_y, yp, new_y, step_paths, stats, deadline)
    return new_y, step_paths


def _wait_transitions(game: Game, rnd: _Round, x: Any, live_y: Any, not_fair: Any, stats: Stats,
                      deadline: Deadline) -> tuple[Any, Any]:
    """``nu X. Z & cpre(live_y | (X' & ~A))`` on transitions (a goal or assumption that reads next
    values), and the fixpoint primed."""
    xp = game.prime(x)
    while True:
        stats.x += 1
        deadline.progress("gr1 fixpoint (X iterations)", stats.x, None)
        nx = game.cpre_within(live_y | (xp & not_fair), rnd.zs, stats)
        if nx == x:
            return x, xp
        x, xp = nx, game.prime(nx)


def _wait_fixpoint(game: Game, x: Any, fixed: tuple[Any, Any], wait: tuple[Any, Any], stats: Stats,
                   deadline: Deadline, first: Any = None) -> tuple[Any, Any]:
    """``nu X. fixed | (wait & cpre(X'))`` from a start above it; the fixpoint and its primed form.

    The start is ``Z`` (plain) with ``first``, or a recycled ``X'`` (primed: the form the targets
    and the recycler keep) without.

    ``fixed`` and ``wait`` come in both forms (plain, primed). When a goal ``J`` and an
    assumption ``A`` read no next values, the step splits by cases on the current state
    (``Y`` and ``X`` lie inside ``Z``):
    ``X = Z & ((J & cpre(Z')) | (~J & A & cpre(Y')) | (~J & ~A & cpre((Y | X)')))``, so each
    target is a set of next states; ``X`` is kept as ``Y | X``, which has the same greatest
    fixpoint contribution (``Y'`` is already a target). It iterates alternately on the plain and
    on the mirrored relations, so the set is never renamed: a step maps a current-state set to a
    next-state set, the following step maps it back. ``first`` is the first iterate (primed)
    when the caller has it without a product (from ``Z``: ``fixed' | (wait' & cpre(Z')')``).

    The end is found as soon as an iterate repeats the one before it, though the two are in
    different forms: where their diagrams have the same number of nodes (as equal sets do while
    each bit and its primed copy sit in the same relative order), ``X_(k+1)`` is renamed once
    and compared (on dynamic navigation a renaming costs a third of a product, counting nodes
    2 % of one). The comparison decides, the node count only says when to make it. Only the
    first ``EARLY_END_CHECKS`` iterates are looked at: a long fixpoint would pay a count on every
    iterate to save one product (the grid's ``nu X`` run about 100 iterates of products of 0.2 ms:
    checked throughout, N = 128 took 13.7 s of CPU against 11.9). Where the check does not fire,
    comparing each iterate with the one two steps back (same form; the end one product later)
    ends the loop (dynamic navigation: 5 -> 3 products per ``nu X``, with ``first``).
    """
    (fixed, fixed_p), (wait, wait_p) = fixed, wait
    mgr = game.mgr
    cur, cur_primed, before = x, first is None, None   # X_k, its form, X_(k-1) (the other form)
    size, checks = mgr.dag_size(cur), EARLY_END_CHECKS
    while True:
        stats.x += 1
        deadline.progress("gr1 fixpoint (X iterations)", stats.x, None)
        if first is not None:
            nxt, first = first, None
        elif cur_primed:
            nxt = fixed | game.cpre_within(cur, wait, stats)            # X_(k+1), plain
        else:
            nxt = fixed_p | game.cpre_mirrored(cur, wait_p, stats)      # X_(k+1), primed
        if nxt == before:                                               # X_(k+1) = X_(k-1): X_k is it
            return (nxt, cur) if cur_primed else (cur, nxt)
        if checks:
            checks -= 1
            new_size = mgr.dag_size(nxt)
            if new_size == size and game.prime(nxt) == cur:            # X_(k+1) = X_k
                return (nxt, cur) if cur_primed else (cur, nxt)
            size = new_size
        before, cur, cur_primed = cur, nxt, not cur_primed


def _reads_next(game: Game, u: Any) -> bool:
    """True when a BDD depends on some next-state bit."""
    return not game.mgr.support(u).isdisjoint(game.enc.next_bits)

"""The world-state form of a deterministic game whose system only picks actions (issue 17, the vault).

In the games ADLnE planning problems become (``adlne.translate_gr1``), a state is a world ``x``
(the inputs) and the action ``y`` the system chose in it (the outputs). The environment's next
world is a function of both, the system's next action is constrained by the next world only
(``PRE*(a)'``), and the goals and fairness assumptions read the world only. The fixpoint of
``game.solve_game`` then carries sets over ``(x, y)``: each attractor layer holds, for every
action, the worlds from which that action makes progress, and grows with the number of actions
times the world layer (the vault's layers grow as N^3; the world layers as N^2).

When the game has that shape and the environment is deterministic (checked, below), the same
fixpoint (Bloem et al., JCSS 2012, section 4; the code of ``game.solve_game``, unchanged) runs
on the turn-based game over worlds in which the system picks its action and the environment's
function moves the world; its controllable predecessor is one relational product with a
world-to-world relation:

    wpre(S) = stuck | exists x'. step(x, x') & S(x')
    step(x, x') = exists y. Rs(x, y) & safe_pre(x, y) & dom & rho_e(x, y, x')
    stuck(x)    = exists y. Rs(x, y) & safe_pre(x, y) & dom & ~(exists x'. rho_e)

with ``Rs`` the SYS_TRANS parts that read next outputs, read on the current state. It is exact:
``forall x'. rho_e -> S'`` equals ``stuck | exists x'. rho_e & S'`` where ``rho_e`` has at most
one successor, and ``exists y`` commutes with ``exists x'``. The plays of both games are the same
sequences of worlds and actions (the system's choice of ``y'`` after ``x'`` is its move at
``x'``), so a state ``(x, y)`` of the original game wins exactly when its successor world wins:
``W = lift(W_world)``, ``lift(S) = dom & safe_pre & (stuck_xy | exists x'. rho_e & S')``.
The strategy picks at each world the lowest action whose successor lies in the lowest target
(world rank, then assumption), as ``strategy.positional`` does on the original sets.
"""

from __future__ import annotations

from bisect import bisect_left
from dataclasses import dataclass
from typing import Any, Callable, Mapping, Sequence

from adlne.limits import Deadline

from .encoding import disjoin
from .arena import Game, Stats
from .game import SysFixpoint, solve_game
from .layers import LazySequence, LazyTargets


def applicability(game: Game, deadline: Deadline) -> str:
    """Why the world form does not apply to ``game`` ('' when it does)."""
    mgr, enc = game.mgr, game.enc
    if not enc.outputs:
        return "the game has no outputs"
    cur_in = frozenset(enc.cur_inputs)
    for u in game.goals + game.fairness:
        if not mgr.support(u) <= cur_in:
            return "a goal or fairness assumption reads more than the current inputs"
    if not mgr.support(game.rho_s_out) <= frozenset(enc.next_bits):
        return "a SYS_TRANS part that reads next outputs also reads current values"
    if not mgr.support(game.theta_e) <= cur_in:
        return "ENV_INIT reads outputs"
    if not deterministic(mgr, game.rho_e & game.dom, _in_order(enc, enc.next_inputs), deadline):
        return "the environment's moves are not deterministic"
    return ""


def _in_order(enc: Any, bits: Sequence[str]) -> tuple[str, ...]:
    """``bits`` in the variable order (so halves of the list are neighbouring levels)."""
    level = {b: k for k, b in enumerate(enc.order)}
    return tuple(sorted(bits, key=lambda b: level.get(b, 0)))


def deterministic(mgr: Any, rel: Any, bits: tuple[str, ...], deadline: Deadline) -> bool:
    """Whether ``rel`` allows at most one valuation of ``bits`` for each valuation of the others.

    Two different valuations differ at some bit, and then so do the projections of ``rel`` onto
    whichever half of ``bits`` holds it; a projection of a function is a function. So the test
    splits the bits in halves recursively and, for a single bit ``b``, asks that ``rel[b=1]`` and
    ``rel[b=0]`` are disjoint: about ``log2(len(bits))`` quantifications of each node.
    """
    stack = [(rel, bits)]
    while stack:
        deadline.check("gr1 world form (determinism)")
        u, bs = stack.pop()
        if u == mgr.false or not bs:
            continue
        if len(bs) == 1:
            if (mgr.cofactor(u, {bs[0]: True}) & mgr.cofactor(u, {bs[0]: False})) != mgr.false:
                return False
            continue
        half = len(bs) // 2
        stack.append((mgr.exist(bs[half:], u), bs[:half]))
        stack.append((mgr.exist(bs[:half], u), bs[half:]))
    return True


@dataclass(frozen=True)
class WorldGame:
    """The game over worlds (current inputs only), with what ``game.solve_game`` reads of a ``Game``."""

    full: Game
    moves: Any          # Rs & safe_pre & dom over (x, y): the actions the system may take in x
    step: Any           # exists y. moves & rho_e, over (x, x')
    step_mirror: Any    # step with current and next bits exchanged
    stuck: Any          # worlds with a move after which the environment has none (the system wins)
    stuck_xy: Any       # dom & ~(exists x'. rho_e), over (x, y)
    init_step: Any      # exists y. theta_s & safe_pre & dom & rho_e, over (x, x')
    init_stuck: Any
    stuck_mirror: Any = None   # stuck as a set of next worlds (renamed once, for cpre_mirrored)

    #: ``game.solve_game`` makes the attractor layers alternately as sets of worlds and of next
    #: worlds, never renaming them while it runs (``layers.mirrored_attractor``); the readers
    #: here (the binary search of ``WorldStrategy``, ``LiftedRanks.at``) read few layers or either form.
    mirrored_layers = True

    @property
    def mgr(self) -> Any:
        """The BDD manager."""
        return self.full.mgr

    @property
    def enc(self) -> Any:
        """The encoding (the same bits as the full game)."""
        return self.full.enc

    @property
    def dom(self) -> Any:
        """Every world of the declared domains."""
        return self.full.dom_inputs

    @property
    def safe_pre(self) -> Any:
        """The safety parts are inside ``step``: every world may be a target."""
        return self.full.dom_inputs

    @property
    def goals(self) -> tuple[Any, ...]:
        """The goals (sets of worlds)."""
        return self.full.goals

    @property
    def fairness(self) -> tuple[Any, ...]:
        """The fairness assumptions (sets of worlds)."""
        return self.full.fairness

    def prime(self, u: Any) -> Any:
        """A set of worlds as a set of next worlds, and back."""
        return self.full.prime(u)

    def cpre_within(self, target: Any, within: Any, stats: Stats) -> Any:
        """``within & wpre(target)`` for a ``target`` over next worlds (and the current one) (one relational product)."""
        stats.cpre += 1
        out = within & (self.stuck | self.mgr.and_exists(self.step, target, self.enc.next_inputs))
        return out

    def cpre_mirrored(self, target: Any, within_next: Any, stats: Stats) -> Any:
        """``prime(within & wpre(prime(target)))`` on the mirrored relation: no renaming."""
        stats.cpre += 1
        e = self.mgr.and_exists(self.step_mirror, target, self.enc.cur_inputs)
        stuck = self.prime(self.stuck) if self.stuck_mirror is None else self.stuck_mirror
        out = within_next & (stuck | e)
        return out

    def initial_ok(self, winning: Any) -> bool:
        """For every initial world some initial action (SYS_INIT) leads into ``winning``."""
        mgr = self.mgr
        ok = self.init_stuck | mgr.and_exists(self.init_step, self.prime(winning), self.enc.next_inputs)
        return mgr.forall(self.enc.cur_inputs, ~self.full.theta_e | ok) == mgr.true

    def lift(self, worlds: Any) -> Any:
        """The states ``(x, y)`` of the full game whose successor world lies in ``worlds``."""
        g = self.full
        after = self.mgr.and_exists(g.rho_e, self.prime(worlds), self.enc.next_inputs)
        return g.dom & g.safe_pre & (self.stuck_xy | after)

    def lift_at(self, worlds: Any, x: Mapping[str, bool]) -> Any:
        """``lift(worlds)`` at one world ``x`` (a set of actions; cheap: the relation is cut first)."""
        return self.lifter_at(x)(worlds)

    def lifter_at(self, x: Mapping[str, bool]) -> Callable[[Any], Any]:
        """``lift_at(., x)`` for many sets of worlds: the relation cut at ``x`` once, renamed, not the sets.

        Cut at ``x``, ``rho_e`` reads only the action and the next world; renaming its next world
        to the current one (a small BDD) lets each set of worlds be used as it is, where priming
        the set would rebuild a layer of tens of thousands of nodes per call.
        """
        g, mgr, enc = self.full, self.mgr, self.enc
        return self.lifters_at(x)[0]

    def lifters_at(self, x: Mapping[str, bool]) -> tuple[Callable[[Any], Any], Callable[[Any], Any]]:
        """``lifter_at(x)`` and the same for sets of next worlds (the relation cut at ``x``, unrenamed)."""
        g, mgr, enc = self.full, self.mgr, self.enc
        cut = mgr.cofactor(g.rho_e, x)
        rho = mgr.swap(cut, dict(zip(enc.next_inputs, enc.cur_inputs)))
        allowed = mgr.cofactor(g.dom & g.safe_pre, x)
        stuck = mgr.cofactor(self.stuck_xy, x)
        return (lambda worlds: allowed & (stuck | mgr.and_exists(rho, worlds, enc.cur_inputs)),
                lambda next_worlds: allowed & (stuck | mgr.and_exists(cut, next_worlds, enc.next_inputs)))


def world_game(game: Game) -> WorldGame:
    """The world form of ``game`` (call only where ``applicability`` is '')."""
    mgr, enc = game.mgr, game.enc
    outs = enc.cur_outputs
    rs = game.prime(game.rho_s_out)                  # Rs(x, y): the next-output parts on the current state
    moves = rs & game.safe_pre & game.dom
    stuck_xy = game.dom & ~mgr.exist(enc.next_inputs, game.rho_e)
    step = mgr.and_exists(moves, game.rho_e, outs)
    init = game.theta_s & game.safe_pre & game.dom
    stuck = mgr.exist(outs, moves & stuck_xy)
    return WorldGame(game, moves, step, game.prime(step), stuck, stuck_xy,
                     mgr.and_exists(init, game.rho_e, outs), mgr.exist(outs, init & stuck_xy), game.prime(stuck))


class LiftedRanks(LazySequence):
    """The attractor layers of one goal on full states, lifted from the world layers when read.

    Layer ``k`` is ``(J & W) | lift(Y_k)`` (a goal state, or a state whose successor is at world
    rank ``k``); ``at`` gives the layers at one world without lifting whole layers. A goal with no
    world layer (no world wins) still has one full layer, ``lift(false)``: the states after whose
    action the environment has no move, as the full form's ``cpre(false)`` holds them.
    """

    def __init__(self, wg: WorldGame, goal: Any, winning: Any, layers: tuple[Any, ...]):
        layers = layers if len(layers) else (wg.mgr.false,)
        self.wg, self.goal, self.winning, self.layers = wg, goal, winning, layers
        self._cache: dict[int, Any] = {}

    def item(self, k: int) -> Any:
        """Full layer ``k``, lifted once."""
        if k not in self._cache:
            self._cache[k] = (self.goal & self.winning) | self.wg.lift(self.layers[k])
        return self._cache[k]

    def cut_at(self, x: Mapping[str, bool]) -> Callable[[int], Any]:
        """Layer ``k`` cut at world ``x`` (every current input fixed), for any ``k`` in any order
        (the controller's binary search over the growing layers)."""
        mgr = self.mgr
        in_goal = mgr.cofactor(self.goal, x) == mgr.true
        lifts = self.wg.lifters_at(x)
        known = getattr(self.layers, "known", None)     # layers.LayerView: either form, not renamed
        form = known if known is not None else (lambda k: (self.layers[k], False))
        top = lifts[form(len(self) - 1)[1]](form(len(self) - 1)[0]) if in_goal else mgr.false

        def cut(k: int) -> Any:
            layer, primed = form(k)
            return top | lifts[primed](layer)
        return cut

    @property
    def mgr(self) -> Any:
        """The BDD manager."""
        return self.wg.mgr


def solve_world(game: Game, stats: Stats, deadline: Deadline, recycle: bool = True,
                targets: bool = True) -> SysFixpoint:
    """``game.solve_game`` on the world form, with the winning region, ranks and moves of the full game."""
    wg = world_game(game)
    wfix = solve_game(game=wg, stats=stats, deadline=deadline, recycle=recycle,  # type: ignore[arg-type]
                      targets=targets)
    winning = wg.lift(wfix.winning)
    if not wfix.complete:
        return SysFixpoint(winning, False, False, (), ())
    ranks = tuple(LiftedRanks(wg, g, winning, r) for g, r in zip(game.goals, wfix.ranks))
    moves = None
    if targets and wfix.realizable:
        initial = winning & game.theta_e & game.theta_s & game.dom
        moves = WorldStrategy(wg, wfix.winning, initial, wfix.paths)
    return SysFixpoint(winning, wfix.realizable, True, wfix.paths, ranks, moves)   # paths: world targets


class WorldStrategy:
    """The strategy of the world form: at each world, the lowest action into its first target.

    At a goal world any action into the winning worlds; elsewhere the first of the world
    fixpoint's ``(progress, all)`` targets (over the world and the next world, in the order rank,
    assumption) that some action reaches, a progress move where there is one (``strategy.positional`` on the
    original sets). Calling it gives the moves at every world the strategy reaches from the
    winning initial states (a breadth-first search that chooses as it goes, so no set of the
    search is larger than its frontier); ``at`` gives them at any other world on demand.
    """

    SMALL = 16      # frontiers up to this many worlds: each world by binary search on the targets

    def __init__(self, wg: WorldGame, winning: Any, initial: Any, paths: tuple[tuple[tuple[Any, Any], ...], ...]):
        self.wg, self.winning, self.initial, self.paths = wg, winning, initial, paths
        self.winning_p = wg.prime(winning)
        self.monotone = len(wg.fairness) == 1       # then the targets only grow (see ``_one``)
        self.reached: tuple[Any, ...] | None = None  # per goal, the states reached (after a call)
        self.rounds: tuple[list[Any], ...] | None = None  # per goal, the moves chosen in each round
        self._last_hit: dict[int, int] = {}     # per goal, the target the last world took (``_first_hit``)

    def __call__(self, deadline: Deadline | None = None) -> tuple[Any, ...]:
        """Per goal: the determinized moves over (next inputs, next outputs) on the reachable worlds."""
        from .strategy import goal_advance

        deadline = Deadline.of(deadline)
        wg, mgr = self.wg, self.wg.mgr
        g, enc = wg.full, wg.enc
        m = len(self.paths)
        adv = goal_advance(g)
        done = [mgr.false] * m                   # worlds chosen at, per goal
        chosen = [mgr.false] * m
        reached = [mgr.false] * m
        reached[0] = self.initial
        frontier = list(reached)
        by_round: tuple[list[Any], ...] = tuple([] for _ in range(m))   # disjoint worlds, their OR is chosen
        rounds = 0
        while any(f != mgr.false for f in frontier):
            rounds += 1
            deadline.progress("gr1 strategy (world breadth-first layers)", rounds, None)
            new = [mgr.false] * m
            for j in range(m):
                if frontier[j] == mgr.false:
                    continue
                after = [mgr.and_exists(frontier[j] & a, g.rho_e, enc.cur_bits) for a in adv[j]]
                todo = g.prime(disjoin(mgr, list(after))) & ~done[j]      # worlds, current form
                if todo != mgr.false:
                    by_round[j].append(g.prime(self.choose(j, todo, deadline)))
                    chosen[j] |= by_round[j][-1]
                    done[j] |= todo
                for k in range(m):
                    new[k] |= g.prime(after[k] & chosen[j])
            frontier = [new[k] & ~reached[k] for k in range(m)]
            reached = [reached[k] | new[k] for k in range(m)]
        self.reached, self.rounds = tuple(reached), by_round
        return tuple(chosen)

    def at(self, goal: int, here: Mapping[str, bool]) -> Any:
        """The move (over next outputs) at the next world of ``here`` (next inputs fixed), on demand."""
        wg, mgr = self.wg, self.wg.mgr
        enc = wg.enc
        x = {enc.unprime_names[b]: here[b] for b in enc.next_inputs}
        world = wg.dom & _cube(mgr, x)
        if (world & ~self.winning) != mgr.false:
            return mgr.false
        return mgr.cofactor(wg.prime(self.choose(goal, world)), {enc.prime_pairs[b]: v for b, v in x.items()})

    def choose(self, j: int, worlds: Any, deadline: Deadline | None = None) -> Any:
        """Over (x, y): at each of ``worlds`` (winning), the lowest action into its first target."""
        from .strategy import choice_order, determinize

        wg, mgr = self.wg, self.wg.mgr
        enc = wg.enc
        goal = wg.goals[j]
        out = mgr.false
        at_goal = worlds & goal
        if at_goal != mgr.false:
            out |= self._into(at_goal, self.winning_p)
        rest = worlds & ~goal
        if rest != mgr.false:
            count = mgr.count(rest, len(enc.cur_inputs))
            if count == 1:                       # a run's one next world: it is its own cube
                out |= self._one(j, rest, mgr.pick_one(rest, enc.cur_inputs))
            elif count <= self.SMALL:
                for a in mgr.pick_iter(rest, enc.cur_inputs):
                    out |= self._one(j, _cube(mgr, a), a)
            else:
                out |= self._scan(j, rest, deadline)
        return determinize(wg.full, out, choice_order(wg.full, primed=False), deadline)

    def _covers(self, worlds: Any, target: Any) -> Any:
        """The worlds of ``worlds`` with an action into ``target`` (over the world and the next world)."""
        wg = self.wg
        return worlds & (wg.stuck | wg.mgr.and_exists(wg.step & worlds, target, wg.enc.next_inputs))

    def _into(self, worlds: Any, target: Any, near: Any = None, x: Mapping[str, bool] | None = None) -> Any:
        """The moves ``(x, y)`` at ``worlds`` whose successor lies in ``target`` (``near``: ``target``
        cut to the successors of ``worlds`` already; ``x``: the values of ``worlds`` when it is one world)."""
        wg, mgr = self.wg, self.wg.mgr
        # at one world, the moves cut there (its actions: a few nodes over y, no walk below each
        # action's precondition) times the world, where ``worlds & moves`` walks the world's bits
        # under every action
        here = worlds & (wg.moves if x is None else mgr.cofactor(wg.moves, x))
        if near is None:
            near = target & mgr.and_exists(worlds, wg.step, wg.enc.cur_inputs)   # successors of worlds only
        after = mgr.and_exists(wg.full.rho_e, here & near, wg.enc.next_inputs)
        return after | (here & wg.stuck_xy)

    def _pick(self, worlds: Any, progress: Any, p: Any) -> Any:
        """Moves into ``p``, into ``progress`` where one exists."""
        if progress is p:
            return self._into(worlds, p)
        ahead = self._covers(worlds, progress)
        return self._into(ahead, progress) | self._into(worlds & ~ahead, p)

    def _one(self, j: int, world: Any, x: Mapping[str, bool] | None = None) -> Any:
        """One world (``x``: its values): its first target, by binary search when the targets only grow."""
        wg, mgr = self.wg, self.wg.mgr
        paths = self.paths[j]
        if not self.monotone:
            return self._scan(j, world, None)
        lo, hi = 0, len(paths) - 1
        succ = mgr.and_exists(world, wg.step, wg.enc.cur_inputs)   # its next worlds (a few)
        lazy = isinstance(paths, LazyTargets)    # layers.py: meet the few next worlds, rename no layer
        moves = world & succ
        if lazy:
            # the next worlds as worlds stand in for prime(world & succ): a layer (a set of worlds)
            # meets one exactly when it meets the other, and ``_into`` cuts ``meet``'s result to
            # ``world`` again; renaming ``succ`` alone keeps the order (renaming ``world & succ``
            # moved every bit past its partner)
            moves_p = wg.prime(succ)
            hits = lambda k: paths.hits(k, moves, moves_p)           # noqa: E731
        else:
            hits = lambda k: (moves & paths[k][1]) != mgr.false      # noqa: E731
        if (world & wg.stuck) == mgr.false:      # else every target is reached (the environment is stuck)
            # a target (over x and x') is reached when it meets the world and its next worlds
            lo = self._first_hit(j, lo, hi, hits)
        if lazy:                                 # one target each (progress is all: no waiting)
            return self._into(world, None, paths.meet(lo, moves, moves_p), x)
        progress, p = paths[lo]
        return self._pick(world, progress, p)

    def _first_hit(self, j: int, lo: int, hi: int, hits: Callable[[int], bool]) -> int:
        """The first of the growing targets ``lo..hi`` that ``hits`` (the last if none before it does).

        A run moves one rank down per step, so the target of this world is most often the one
        below the previous world's: that guess is kept when ``hits`` is true there and false just
        below it (exactly the first hit, as the targets only grow), else the binary search decides.
        The guess costs two tests where the search costs about log2 of the targets (8 on the
        vault at N = 100).
        """
        guess = self._last_hit.get(j, hi + 1) - 1      # one target per rank (``monotone``: one assumption)
        if lo < guess < hi and hits(guess) and not hits(guess - 1):
            found = guess
        elif guess == lo and lo < hi and hits(lo):
            found = lo
        else:
            found = bisect_left(range(lo, hi), True, key=hits) + lo   # the targets grow with k
        self._last_hit[j] = found
        return found

    def _scan(self, j: int, worlds: Any, deadline: Deadline | None) -> Any:
        """Every target in order, for the worlds not yet covered."""
        mgr = self.wg.mgr
        out, remaining = mgr.false, worlds
        for progress, p in self.paths[j]:
            if deadline is not None:
                deadline.check("gr1 strategy (world targets)")
            cases = self._covers(remaining, p)
            if cases == mgr.false:
                continue
            out |= self._pick(cases, progress, p)
            remaining &= ~cases
            if remaining == mgr.false:
                break
        return out


def _cube(mgr: Any, values: Mapping[str, bool]) -> Any:
    """The conjunction of the literals of ``values``."""
    return mgr.cube(values)

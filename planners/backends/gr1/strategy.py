"""Strategy extraction with a goal counter, the forced run, the symbolic automaton size, stepping.

From the iterates of the last ``Z`` round (``game.solve_game``), the positional strategy for
goal ``j`` takes, for every state and next input, the first target in the order
(rank, assumption) that the system can reach: so within the winning region it always moves to
the lowest attractor rank, and on deterministic problems its run is a shortest plan (Bloem et
al., JCSS 2012, section 5; Slugs does the same). It is made a function by fixing the next
outputs bit by bit (``choice_order``: the lowest action number among the best moves). The
automaton is counted as Slugs' ``--explicitStrategy`` counts it: a state is a full valuation of
all variables plus the index of the goal being pursued, every winning initial state included,
and the goal index jumps over every goal the transition satisfies. (Slugs breaks ties by the
least significant bit first, so its automaton for the same game may differ in size.)
"""

from __future__ import annotations

from bisect import bisect_left
from dataclasses import dataclass
from typing import Any, Callable, Hashable, Mapping

from adlne.errors import PlannersError
from adlne.gr1spec import GR1Spec
from planners.base import Automaton as ProtocolAutomaton
from planners.base import AutomatonState, Move

from . import world_run
from .arena import Game, Stats
from .game import SysFixpoint
from .layers import SplitTargets


class StrategyError(PlannersError):
    """A state handed to a controller is outside the winning region or unreachable under the strategy."""


def choice_order(game: Game, primed: bool = True) -> tuple[str, ...]:
    """Output bits in the order ties are broken: declaration order, most significant bit first.

    Fixing each bit to 0 when possible picks, among the moves of the lowest rank, the smallest
    value of the first output, then of the next (for ADLnE: the lowest action number).
    """
    return tuple(b for v in game.enc.outputs for b in (v.next_bits if primed else v.bits))


def slugs_state_order(game: Game, primed: bool = False) -> tuple[str, ...]:
    """All current (or next) bits in Slugs' order: inputs, then outputs, least significant first."""
    enc = game.enc
    return tuple(b for v in enc.inputs + enc.outputs
                 for b in reversed(v.next_bits if primed else v.bits))


def determinize(game: Game, u: Any, bits: tuple[str, ...], deadline: Any = None) -> Any:
    """Keep, for every valuation of the other variables, one valuation of ``bits``: 0 first, in order."""
    mgr = game.mgr
    for k, b in enumerate(bits):
        if deadline is not None:
            deadline.check("gr1 strategy")
        lit = mgr.var(b)
        can_zero = mgr.exist(bits[k:], u & ~lit)
        u &= ~can_zero | ~lit
    return u


def positional(game: Game, paths: tuple[tuple[Any, Any], ...], deadline: Any = None) -> Any:
    """For each (state, next input) the moves of the first target that covers it.

    Each target is ``(progress, all)``: ``progress`` reaches the goal or a lower rank, ``all``
    also allows waiting in the current layer while the fairness assumption is false. Where a
    progress move exists only progress moves are kept (so the robot does not idle while it
    could advance); both kinds keep the play winning. ``rho_s`` is conjoined once at the end:
    ``&`` distributes over the union of the targets' moves (dynamic navigation: 54 products
    with it saved).
    """
    if isinstance(paths, SplitTargets):
        return _positional_split(game, paths, deadline)
    mgr = game.mgr
    out = game.enc.next_outputs
    covered = mgr.false
    strat = mgr.false
    for k, (progress, p) in enumerate(paths):
        if deadline is not None:
            deadline.progress("gr1 strategy (targets)", k, len(paths))
        # exists y'. rho_s & p is (the SYS_TRANS parts without next outputs) & exists y'. rho_s_out & p;
        # where those parts fail no move exists for any target, so the smaller product suffices
        cases = mgr.and_exists(game.rho_s_out, p, out) & ~covered
        if progress is p:
            strat |= cases & p
        else:
            ahead = mgr.and_exists(game.rho_s_out, progress, out) & cases
            strat |= (ahead & progress) | ((cases & ~ahead) & p)
        covered |= cases
    return strat & game.rho_s


def _positional_split(game: Game, paths: SplitTargets, deadline: Any = None) -> Any:
    """``positional`` on targets kept as parts ``(Y', X', ~A)`` (``layers.SplitTargets``): the same
    strategy from products on next-state sets.

    With ``E(T) = exists y'. rho_s_out & T`` and ``c & E(T) = E(c & T)`` for the goal ``J`` and
    ``~A``, which read no next output: ``E(progress) = (J & E(Z')) | E(Y')``, made once per rank
    (the rank's assumptions share ``Y'``), and ``E(all) = E(progress) | (~A & E(X'))``. Where no
    progress move exists (``cases & ~ahead``, inside ``~A``), the moves kept are ``X'`` alone:
    ``all``'s other transitions there break ``rho_s_out``, and ``rho_s`` is conjoined at the end,
    so the result is ``positional``'s.
    """
    mgr = game.mgr
    out = game.enc.next_outputs
    reach_e = paths.goal & mgr.and_exists(game.rho_s_out, paths.zp, out)   # E(J & Z')
    covered = strat = mgr.false
    last_yp = prog = progress = None
    for k, (yp, xp, waiting) in enumerate(paths.rows):
        if deadline is not None:
            deadline.progress("gr1 strategy (targets)", k, len(paths.rows))
        if last_yp is None or yp != last_yp:
            last_yp, progress = yp, None
            prog = reach_e | mgr.and_exists(game.rho_s_out, yp, out)
        ahead = prog & ~covered
        cases = ahead if waiting is None else ahead | (waiting & mgr.and_exists(game.rho_s_out, xp, out) & ~covered)
        if ahead != mgr.false:
            if progress is None:
                progress = paths.reach | yp
            strat |= ahead & progress
        if waiting is not None:
            strat |= (cases & ~ahead) & xp
        covered |= cases
    return strat & game.rho_s


def goal_advance(game: Game) -> tuple[tuple[Any, ...], ...]:
    """``adv[j][k]``: the transitions after which the counter moves from goal ``j`` to goal ``k``."""
    mgr = game.mgr
    goals = game.goals
    m = len(goals)
    every = mgr.true
    for g in goals:
        every &= g
    out = []
    for j in range(m):
        row = []
        for k in range(m):
            if k == j:
                row.append(mgr.true if m == 1 else (~goals[j] | every))
                continue
            u = mgr.true
            d = j
            while d != k:
                u &= goals[d]
                d = (d + 1) % m
            row.append(u & ~goals[k])
        out.append(tuple(row))
    return tuple(out)


@dataclass(frozen=True)
class Run:
    """A forced run from the initial state: full valuations, step by step, or why there is none."""

    states: tuple[dict[str, int], ...]
    reason: str = ""

    @property
    def forced(self) -> bool:
        """True when the run exists (one initial state, one environment move at every step)."""
        return not self.reason


class Strategy:
    """A winning strategy (or, when unrealizable, the evidence against one) for one specification."""

    def __init__(self, spec: GR1Spec, game: Game, fixpoint: SysFixpoint, stats: Stats,
                 witness: Any = None, counter: Any = None, deadline: Any = None):
        self.spec = spec
        self.deadline = deadline
        self.game = game
        self.fixpoint = fixpoint
        self.stats = stats
        self.realizable = fixpoint.realizable
        self.witness = witness
        self.counter = counter
        self._moves: tuple[Any, ...] | None = None
        self._adv: tuple[tuple[Any, ...], ...] | None = None
        self._steps: tuple[tuple[Any, ...], ...] | None = None
        self._round_hint: dict[int, int] = {}     # per goal, where ``_choice_by_round`` looks first
        self._reached: tuple[Any, ...] | None = None   # ``reachable``'s answer, computed once
        self._size: int | None = None                   # ``size``'s, counted once

    # --- symbolic parts ----------------------------------------------------------------------
    @property
    def winning(self) -> Any:
        """The system's winning region (a BDD over current inputs and outputs)."""
        return self.fixpoint.winning

    @property
    def moves(self) -> tuple[Any, ...]:
        """Per goal: the determinized strategy relation over (state, next inputs, next outputs)."""
        if self._moves is None:
            self._need_realizable()
            if self.fixpoint.moves is not None:          # the world form (world.py) chooses them
                self._moves = self.fixpoint.moves(self.deadline)
                return self._moves
            order = choice_order(self.game)
            self._moves = tuple(determinize(self.game, positional(self.game, p, self.deadline), order,
                                            self.deadline)
                                for p in self.fixpoint.paths)
        return self._moves

    def choice_at(self, goal: int, here: Mapping[str, bool]) -> Any:
        """The strategy's next outputs at ``here`` (current bits and next inputs), as a BDD over them."""
        mgr = self.game.mgr
        moves = self.moves[goal]
        rounds = getattr(self.fixpoint.moves, "rounds", None)
        rounds = rounds[goal] if rounds is not None else None
        choice = self._choice_by_round(goal, here, rounds) if rounds else mgr.cofactor(moves, here)
        if choice == mgr.false and self.fixpoint.moves is not None:    # world form: off the reached worlds
            choice = self.fixpoint.moves.at(goal, here)
        return choice

    def _choice_by_round(self, goal: int, here: Mapping[str, bool], rounds: list[Any]) -> Any:
        """``moves[goal]`` cut at ``here`` from the one breadth-first round whose worlds hold it (world form).

        The rounds' moves are at disjoint worlds and their disjunction is ``moves[goal]``, so the
        cut of the one round that meets ``here`` is the cut of the whole, on a diagram of a few
        worlds (the whole one's next outputs come first in the order: cutting it walks a branch
        per action, 6 ms a step on the vault at N = 100). A run goes round by round: the search
        starts after the last round found.
        """
        mgr = self.game.mgr
        cube = mgr.cube(here)
        start = self._round_hint.get(goal, 0) % len(rounds)
        for i in (*range(start, len(rounds)), *range(start)):
            if (rounds[i] & cube) != mgr.false:
                self._round_hint[goal] = i + 1
                return mgr.cofactor(rounds[i], here)
        return mgr.false

    @property
    def advance(self) -> tuple[tuple[Any, ...], ...]:
        """Goal-counter update relations ``adv[j][k]``."""
        if self._adv is None:
            self._adv = goal_advance(self.game)
        return self._adv

    @property
    def steps(self) -> tuple[tuple[Any, ...], ...]:
        """``steps[j][k]``: strategy moves from goal ``j`` that the environment allows and that lead to goal ``k``."""
        if self._steps is None:
            moves, mgr = self.moves, self.game.mgr
            # the world form's moves cover the states it reached: the steps from those (far smaller)
            within = getattr(self.fixpoint.moves, "reached", None) or (mgr.true,) * len(moves)
            self._steps = tuple(tuple((w & a) & self.game.rho_e & mv for a in row)
                                for mv, w, row in zip(moves, within, self.advance))
        return self._steps

    def initial_states(self) -> Any:
        """Winning initial states (full valuations): where the automaton starts, with goal 0."""
        g = self.game
        return self.winning & g.theta_e & g.theta_s & g.dom

    def winning_initial_count(self) -> int:
        """Number of winning initial states (full valuations)."""
        return self.game.state_count(self.initial_states())

    def reachable(self, deadline: Any = None) -> list[Any]:
        """Per goal index: the states the automaton reaches with it (symbolic breadth-first search).

        Computed once per strategy (``size`` and the export's ``build_automaton`` both ask)."""
        if self._reached is not None:
            return list(self._reached)
        g = self.game
        mgr = g.mgr
        m = len(g.goals)
        reached = [mgr.false] * m
        reached[0] = self.initial_states()
        frontier = list(reached)
        steps = self.steps
        rounds = 0
        while any(f != mgr.false for f in frontier):
            rounds += 1
            if deadline is not None:
                deadline.progress("gr1 automaton (breadth-first layers)", rounds, None)
            new = [mgr.false] * m
            for j in range(m):
                if frontier[j] == mgr.false:
                    continue
                for k in range(m):
                    if steps[j][k] != mgr.false:
                        new[k] |= g.prime(mgr.and_exists(frontier[j], steps[j][k], g.enc.cur_bits))
            for k in range(m):
                frontier[k] = new[k] & ~reached[k]
                reached[k] |= frontier[k]
        self._reached = tuple(reached)
        return reached

    def size(self, deadline: Any = None) -> int:
        """States of the explicit automaton (valuation plus goal index), by symbolic reachability."""
        if self._size is None:
            self._size = sum(self.game.state_count(r) for r in self.reachable(deadline))
        return self._size

    # --- explicit views ------------------------------------------------------------------------
    def winning_states(self, limit: int = 100_000) -> list[dict[str, int]]:
        """Input valuations (the model's states) from which the system wins with some initial output."""
        g = self.game
        enc = g.enc
        u = g.mgr.exist(enc.cur_outputs, g.theta_s & self.winning) & g.dom_inputs
        return self._enumerate(u, enc.cur_inputs, enc.inputs, limit)

    def winning_valuations(self, limit: int = 100_000) -> list[dict[str, int]]:
        """Full valuations (inputs and outputs) in the winning region."""
        g = self.game
        enc = g.enc
        return self._enumerate(self.winning & g.dom, enc.cur_bits, enc.inputs + enc.outputs, limit)

    def _enumerate(self, u: Any, care: tuple[str, ...], which: tuple, limit: int) -> list[dict[str, int]]:
        n = self.game.mgr.count(u, len(care))
        if n > limit:
            raise StrategyError(f"{n} states exceed the limit of {limit} for an explicit listing")
        out = [self.game.enc.decode(a, which) for a in self.game.mgr.pick_iter(u, care)]
        out.sort(key=lambda d: tuple(d[v.name] for v in which))
        return out

    # --- the Strategy protocol of planners.base ------------------------------------------------
    def start(self, state: Mapping[str, int]) -> Hashable:
        """The memory before the first step: nothing chosen yet (the goal counter at 0)."""
        self._need_realizable()
        return ()

    def step(self, state: Mapping[str, int], memory: Hashable) -> Move | None:
        """The move from ``state``: each SYS tag's action; None where the strategy has no move.

        The memory is ``(goal, values)``: the goal counter and the full valuation (inputs and
        outputs) of the previous step, so it is hashable and the step is a pure function of it.
        """
        ctl = Controller(self)
        if memory:
            goal, values = memory  # type: ignore[misc]
            ctl.goal, ctl.values = goal, dict(values)
            ctl.assignment = self.game.enc.cube(ctl.values)
        try:
            actions = ctl.move(state)
        except StrategyError:
            return None
        assert ctl.values is not None
        return Move(actions, (ctl.goal, tuple(sorted(ctl.values.items()))))

    def as_automaton(self, limit: int = 100_000) -> ProtocolAutomaton:
        """The explicit Mealy machine (``planners.base.Automaton``): world values, actions, goal counter."""
        from .export import build_automaton

        aut = build_automaton(self, limit)
        spec_vars = self.spec.inputs + self.spec.outputs
        variables = tuple(v.name for v in spec_vars if self.tag_of(v.name) is None)
        acts = tuple((self.tag_of(v.name), v.name) for v in spec_vars if self.tag_of(v.name) is not None)
        states = []
        for node in aut.nodes:
            here = dict(node.values)
            values = tuple((n, here[n]) for n in variables)
            actions = tuple((tag, self.action_name(out, here[out])) for tag, out in acts)
            states.append(AutomatonState(node.id, values, actions, node.goal, node.successors))
        return ProtocolAutomaton(variables, tuple(t for t, _ in acts), tuple(states), tuple(range(aut.initial)))

    def minimal_machine(self, automaton: Any = None, deadline: Any = None) -> Any:
        """The explicit strategy as a Mealy machine, minimised by bisimulation and the don't-care
        merge of compatible memory states (``minimize.minimize``)."""
        from .export import build_automaton
        from .minimize import mealy_machine, minimize

        aut = automaton if automaton is not None else build_automaton(self, deadline=deadline)
        enc = self.game.enc
        names = tuple(v.name for v in enc.outputs)
        machine = mealy_machine(aut, tuple(v.name for v in enc.inputs), names, names)
        return minimize(machine, deadline)

    # --- stepping ------------------------------------------------------------------------------
    def controller(self) -> "Controller":
        """A fresh controller at the start of a run."""
        self._need_realizable()
        return Controller(self)

    def rank(self, goal: int, assignment: Mapping[str, bool]) -> int:
        """Attractor rank of a state (current bits) for ``goal``: 0 for the first layer; -1 outside."""
        layers = self.fixpoint.ranks[goal]
        mgr = self.game.mgr
        lo, hi = 0, len(layers)
        while lo < hi:
            mid = (lo + hi) // 2
            if mgr.cofactor(layers[mid], assignment) == mgr.true:
                hi = mid
            else:
                lo = mid + 1
        return lo if lo < len(layers) else -1

    def forced_run(self, stop: Callable[[dict[str, int]], bool], max_steps: int = 100_000,
                   deadline: Any = None) -> Run:
        """The run from the one initial input valuation while the environment has one move each step."""
        g = self.game
        enc, mgr = g.enc, g.mgr
        init_x = mgr.exist(enc.cur_outputs, g.theta_e)
        n = mgr.count(init_x, len(enc.cur_inputs))
        if n != 1:
            return Run((), f"{n} initial states: the run is not forced")
        x0 = enc.decode(mgr.pick_one(init_x, enc.cur_inputs), enc.inputs)
        ctl = self.controller()
        states = [dict(x0, **ctl.step(x0))]
        seen = {(tuple(sorted(states[0].items())), ctl.goal)}
        by_steps = world_run.applies(self)
        while not stop(states[-1]):
            if deadline is not None:
                deadline.check("gr1 plan (the forced run)")
            if len(states) > max_steps:
                return Run(tuple(states), f"no goal within {max_steps} steps")
            state = world_run.step_by_steps(self, ctl) if by_steps else None   # world form: its steps
            if state is None:
                options = mgr.cofactor(g.rho_e, ctl.assignment)
                k = mgr.count(options, len(enc.next_inputs))
                if k != 1:
                    return Run(tuple(states), f"the environment has {k} moves at step {len(states)}: "
                                              f"the run is not forced")
                nxt = enc.decode(mgr.pick_one(options, enc.next_inputs), enc.inputs, primed=True)
                state = dict(nxt, **ctl.step(nxt))
            states.append(state)
            key = (tuple(sorted(states[-1].items())), ctl.goal)
            if key in seen:
                return Run(tuple(states), "the run cycles without reaching the goal")
            seen.add(key)
        return Run(tuple(states))

    def env_counter_move(self, controller: "Controller") -> dict[str, int]:
        """The environment's delaying move against ``controller`` (see ``Controller.env_move``)."""
        return controller.env_move()

    def counter_controller(self) -> Any:
        """For an unrealizable game: the environment's counter-strategy, stepped on values."""
        if self.realizable or self.counter is None:
            raise StrategyError("the specification is realizable: there is no counter-strategy")
        from .counter import CounterController
        return CounterController(self.game, self.counter)

    def _need_realizable(self) -> None:
        if not self.realizable or not self.fixpoint.complete:
            raise StrategyError("the specification is unrealizable: there is no winning strategy")
        if not self.fixpoint.paths and self.fixpoint.moves is None:
            raise StrategyError("the fixpoint was solved for realizability only: no strategy targets")

    def tag_of(self, output: str) -> str | None:
        """The SYS tag of an action variable (``act_SYS_1`` -> ``SYS_1``), None for other outputs."""
        if not any(out == output for out, _ in self.spec.action_names):
            return None
        return output[4:] if output.startswith("act_") else output

    def action_name(self, output: str, value: int) -> str | None:
        """The action an output value stands for (None for idle, 0)."""
        if value == 0:
            return None
        return self.spec.action_name(output, value) or f"{output}={value}"


class Controller:
    """Drives the strategy step by step; the goal counter is its memory between calls."""

    def __init__(self, strategy: Strategy):
        self.strategy = strategy
        self.goal = 0
        self.assignment: dict[str, bool] | None = None
        self.values: dict[str, int] | None = None

    def step(self, inputs: Mapping[str, int]) -> dict[str, int]:
        """Outputs for the next input valuation (the first call takes an initial state)."""
        s = self.strategy
        g = s.game
        enc, mgr = g.enc, g.mgr
        try:
            x = {v.name: int(inputs[v.name]) for v in enc.inputs}
        except KeyError as exc:
            raise StrategyError(f"the state gives no value to input {exc.args[0]}") from None
        try:
            xbits = enc.cube(x)
        except ValueError as exc:
            raise StrategyError(str(exc)) from None
        if self.assignment is None:
            ybits = self._initial(xbits)
            goal = 0
        else:
            nbits = {enc.prime_pairs[b]: val for b, val in xbits.items()}
            here = dict(self.assignment, **nbits)
            if mgr.cofactor(g.rho_e, here) != mgr.true:
                raise StrategyError(f"unreachable under the strategy: ENV_TRANS does not allow {x} "
                                    f"after {self.values}")
            choice = s.choice_at(self.goal, here)
            if choice == mgr.false:
                raise StrategyError(f"no strategy move from {self.values} to {x}")
            nyb = next(iter(mgr.pick_iter(choice, enc.next_outputs)))
            full = dict(here, **nyb)
            goal = next(k for k, adv in enumerate(s.advance[self.goal])
                        if mgr.cofactor(adv, full) == mgr.true)
            ybits = {enc.unprime_names[b]: val for b, val in nyb.items()}
        self.goal = goal
        self.assignment = dict(xbits, **ybits)
        y = enc.decode(self.assignment, enc.outputs)
        self.values = dict(x, **y)
        return y

    def _initial(self, xbits: dict[str, bool]) -> dict[str, bool]:
        s = self.strategy
        g = s.game
        mgr = g.mgr
        order = choice_order(g, primed=False)
        ranks = s.fixpoint.ranks[0]
        cut = ranks.cut_at(xbits) if hasattr(ranks, "cut_at") else (lambda k: mgr.cofactor(ranks[k], xbits))
        theta_s = mgr.cofactor(g.theta_s, xbits)
        # the layers grow (Y_1 <= Y_2 <= ..., ``game.SysFixpoint``): the lowest one with an initial
        # choice by binary search, not a scan (the vault's initial state is at rank 203 of 207)
        options: dict[int, Any] = {}
        hit = lambda k: options.setdefault(k, cut(k) & theta_s) != mgr.false      # noqa: E731
        lo = bisect_left(range(len(ranks)), True, key=hit)
        if lo < len(ranks):
            return next(iter(mgr.pick_iter(determinize(g, options[lo], order), g.enc.cur_outputs)))
        raise StrategyError(f"initial state {g.enc.decode(xbits, g.enc.inputs)} is outside the winning region")

    def move(self, state: Mapping[str, int]) -> dict[str, str | None]:
        """SYS tag -> grounded action name (None for idle) for the next state."""
        outputs = self.step(state)
        out: dict[str, str | None] = {}
        for name, value in outputs.items():
            tag = self.strategy.tag_of(name)
            if tag is not None:
                out[tag] = self.strategy.action_name(name, value)
        return out

    def env_move(self, limit: int = 4096) -> dict[str, int]:
        """The environment's delaying move: next inputs after which the strategy's rank is highest.

        Moves that let the goal counter advance count as worst for the environment; the
        fairness assumptions are not taken into account (a fair adversary must still meet them).
        """
        if self.assignment is None:
            raise StrategyError("env_move needs a current state: call step or move first")
        s = self.strategy
        g = s.game
        enc, mgr = g.enc, g.mgr
        options = mgr.cofactor(g.rho_e, self.assignment)
        best: tuple[tuple[int, int], dict[str, int]] | None = None
        for n, a in enumerate(mgr.pick_iter(options, enc.next_inputs)):
            if n >= limit:
                break
            here = dict(self.assignment, **a)
            choice = s.choice_at(self.goal, here)
            nyb = next(iter(mgr.pick_iter(choice, enc.next_outputs)))
            full = dict(here, **nyb)
            goal = next(k for k, adv in enumerate(s.advance[self.goal])
                        if mgr.cofactor(adv, full) == mgr.true)
            cur = {enc.unprime_names[b]: val for b, val in full.items() if b in enc.unprime_names}
            score = (0 if goal != self.goal else 1, s.rank(self.goal, cur))
            x = enc.decode(a, enc.inputs, primed=True)
            if best is None or score > best[0]:
                best = (score, x)
        if best is None:
            raise StrategyError(f"the environment has no move from {self.values}")
        return best[1]

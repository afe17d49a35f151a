"""When there is no strategy: the environment's counter-strategy and a short witness play.

The environment's winning region is the dual of the system's fixpoint (R. Koenighofer,
G. Hofferek, R. Bloem, "Debugging formal specifications using simple counterstrategies",
FMCAD 2009; Bloem et al., JCSS 2012, section 6), computed level by level:

    E = mu Z. OR_j nu Y. AND_i mu X. epre((~J_j | Z') & Y' & (X' | A_i))

with ``epre(T) = exists x'. rho_e & forall y'. (rho_s -> T)``, one relational product each.
Its memory is the blocked goal ``j`` and the assumption ``i`` it is working on. The witness
starts from an initial input valuation for which every system choice loses and plays the
counter-strategy against the system's most resistant reply (the one that keeps the
environment's ranks highest), until the system has no legal move (a guarantee is defeated) or
the play repeats (a lasso in which the goal never holds and every fairness assumption does).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping

from adlne.gr1spec import GR1Spec, Part

from adlne.limits import Deadline

from .arena import Game, Stats, part_name


@dataclass(frozen=True)
class EnvLevel:
    """One level of the environment's least fixpoint: its set, blocked-goal sets and X layers."""

    z: Any
    blocked: tuple[Any, ...]                       # per goal j: nu Y
    layers: tuple[tuple[tuple[Any, ...], ...], ...]  # per goal j, per assumption i: X_1 <= X_2 ...


@dataclass(frozen=True)
class CounterStrategy:
    """The environment's winning region and the levels its strategy walks down."""

    region: Any
    levels: tuple[EnvLevel, ...]


def env_fixpoint(game: Game, stats: Stats, deadline: Deadline) -> CounterStrategy:
    """The environment's winning region, with every iterate its strategy needs."""
    mgr = game.mgr
    z = mgr.false
    levels: list[EnvLevel] = []
    while True:
        stats.z += 1
        zp = game.prime(z)
        new_z = z
        blocked, layers = [], []
        for goal in game.goals:
            live = ~goal | zp
            y = game.dom
            while True:
                deadline.check()
                stats.y += 1
                live_y = live & game.prime(y)
                new_y = y
                layers_j = []
                for a in game.fairness:
                    x = mgr.false
                    ranks = []
                    while True:
                        deadline.check()
                        stats.x += 1
                        nx = game.dom & game.epre(live_y & (game.prime(x) | a), stats)
                        if nx == x:
                            break
                        x = nx
                        ranks.append(x)
                        if a == mgr.true:
                            break
                    new_y &= x
                    layers_j.append(tuple(ranks))
                if new_y == y:
                    break
                y = new_y
            blocked.append(y)
            layers.append(tuple(layers_j))
            new_z |= y
        if new_z == z:
            return CounterStrategy(z, tuple(levels))
        levels.append(EnvLevel(new_z, tuple(blocked), tuple(layers)))
        z = new_z


def _first(mgr: Any, sets: tuple[Any, ...], assignment: Mapping[str, bool]) -> int:
    for k, u in enumerate(sets):
        if mgr.cofactor(u, assignment) == mgr.true:
            return k
    return -1


class EnvController:
    """Plays the counter-strategy: initial inputs, then next inputs after each system reply."""

    def __init__(self, game: Game, counter: CounterStrategy):
        self.game = game
        self.counter = counter
        self.goal = 0
        self.assumption = 0
        self.assignment: dict[str, bool] | None = None

    def initial(self) -> dict[str, bool]:
        """Current-input bits of an initial state from which every initial system choice loses."""
        g = self.game
        mgr = g.mgr
        bad = g.theta_e & mgr.forall(g.enc.cur_outputs, ~g.theta_s | self.counter.region)
        bad = mgr.exist(g.enc.cur_outputs, bad)
        if bad == mgr.false:
            raise ValueError("every initial state is winning for the system")
        return _smallest(g, bad, tuple(b for v in g.enc.inputs for b in reversed(v.bits)))

    def place(self, assignment: Mapping[str, bool]) -> None:
        """Set the current state (current bits of all variables)."""
        self.assignment = dict(assignment)
        self._choose_goal()

    def level(self, assignment: Mapping[str, bool]) -> tuple[int, int]:
        """(level, layer) of a state for the current goal and assumption; higher is farther from winning."""
        mgr = self.game.mgr
        k = _first(mgr, tuple(lv.z for lv in self.counter.levels), assignment)
        if k < 0:
            return (len(self.counter.levels) + 1, 0)
        lv = self.counter.levels[k]
        j = self.goal if mgr.cofactor(lv.blocked[self.goal], assignment) == mgr.true else \
            max(_first(mgr, lv.blocked, assignment), 0)
        layer = _first(mgr, lv.layers[j][self.assumption], assignment)
        return (k, layer)

    def _choose_goal(self) -> None:
        mgr = self.game.mgr
        assert self.assignment is not None
        k = _first(mgr, tuple(lv.z for lv in self.counter.levels), self.assignment)
        if k < 0:
            return
        lv = self.counter.levels[k]
        if mgr.cofactor(lv.blocked[self.goal], self.assignment) != mgr.true:
            self.goal = _first(mgr, lv.blocked, self.assignment)

    def choices(self) -> Any:
        """Next inputs (a BDD over primed input bits) the counter-strategy allows now."""
        g = self.game
        mgr = g.mgr
        assert self.assignment is not None
        k = _first(mgr, tuple(lv.z for lv in self.counter.levels), self.assignment)
        if k < 0:
            return mgr.false
        lv = self.counter.levels[k]
        below = self.counter.levels[k - 1].z if k > 0 else mgr.false
        j, i = self.goal, self.assumption
        ranks = lv.layers[j][i]
        layer = _first(mgr, ranks, self.assignment)
        inner = ranks[layer - 1] if layer > 0 else mgr.false
        paths = ((~g.goals[j] | g.prime(below)) & g.prime(lv.blocked[j])
                 & (g.prime(inner) | g.fairness[i]))
        ok = g.rho_e & mgr.or_forall(g.not_rho_s, paths, g.enc.next_outputs)
        return mgr.cofactor(ok, self.assignment)

    def step(self, next_inputs: Mapping[str, bool], next_outputs: Mapping[str, bool]) -> None:
        """Record the transition the environment and the system made; update the memory."""
        g = self.game
        mgr = g.mgr
        assert self.assignment is not None
        full = dict(self.assignment, **next_inputs, **next_outputs)
        if mgr.cofactor(g.fairness[self.assumption], full) == mgr.true:
            self.assumption = (self.assumption + 1) % len(g.fairness)
        self.assignment = {g.enc.unprime_names[b]: v for b, v in full.items() if b in g.enc.unprime_names}
        self._choose_goal()


class CounterController:
    """The counter-strategy on values, for adversarial simulation of an unrealizable game.

    ``initial()`` gives initial inputs from which every initial system choice loses; after
    that, ``step(outputs)`` takes the system's outputs for the current state and returns the
    environment's next inputs.
    """

    def __init__(self, game: Game, counter: CounterStrategy):
        self.game = game
        self._env = EnvController(game, counter)
        self._x: dict[str, bool] | None = None        # current inputs (bits)
        self._moved = False

    def initial(self) -> dict[str, int]:
        """Initial input values."""
        self._x = self._env.initial()
        self._moved = False
        return self.game.enc.decode(self._x, self.game.enc.inputs)

    def step(self, outputs: Mapping[str, int]) -> dict[str, int]:
        """The next inputs, after the system answered the current inputs with ``outputs``."""
        if self._x is None:
            raise ValueError("call initial() first")
        enc = self.game.enc
        ybits = enc.cube({v.name: int(outputs[v.name]) for v in enc.outputs})
        if not self._moved:
            self._env.place(dict(self._x, **ybits))
        else:
            xp = {enc.prime_pairs[b]: v for b, v in self._x.items()}
            yp = {enc.prime_pairs[b]: v for b, v in ybits.items()}
            self._env.step(xp, yp)
        choice = self._env.choices()
        if choice == self.game.mgr.false:
            raise ValueError("the play left the environment's winning region (an illegal system move?)")
        xn = _smallest(self.game, choice, tuple(b for v in enc.inputs for b in reversed(v.next_bits)))
        self._x = {enc.unprime_names[b]: v for b, v in xn.items()}
        self._moved = True
        return enc.decode(xn, enc.inputs, primed=True)


def _smallest(game: Game, u: Any, order: tuple[str, ...]) -> dict[str, bool]:
    """The assignment of ``order`` in ``u`` that is smallest in that order (0 before 1)."""
    mgr = game.mgr
    if u == mgr.false:
        raise ValueError("no assignment to choose from")
    out: dict[str, bool] = {}
    for b in order:
        zero = mgr.cofactor(u, {b: False})
        if zero != mgr.false:
            out[b], u = False, zero
        else:
            out[b], u = True, mgr.cofactor(u, {b: True})
    return out


@dataclass(frozen=True)
class Witness:
    """A play the environment wins, step by step, and what it defeats."""

    kind: str                           # "initial", "safety" or "liveness"
    defeated: tuple[str, ...]           # the goal or guarantees (readable names)
    steps: tuple[dict[str, int], ...]   # full valuations, step by step
    loop_start: int | None = None       # liveness: the play repeats from this step on
    final_inputs: dict[str, int] | None = None  # safety: the inputs no system move can answer
    truncated: bool = False
    fair: bool = False                  # the environment has fairness assumptions to meet

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready form."""
        return {"kind": self.kind, "defeated": list(self.defeated), "steps": [dict(s) for s in self.steps],
                "fair": self.fair,
                "loop_start": self.loop_start, "final_inputs": self.final_inputs,
                "truncated": self.truncated, "text": self.text()}

    def text(self) -> str:
        """Readable account for the terminal."""
        what = {"initial": "no initial system choice satisfies SYS_INIT",
                "safety": "the environment forces the system into a state where no move satisfies SYS_TRANS",
                "liveness": "the environment keeps a goal false for ever"
                            + (" while meeting every fairness assumption" if self.fair else "")}
        lines = [f"unrealizable: {what[self.kind]}", "defeated: " + "; ".join(self.defeated)]
        prev: dict[str, int] = {}
        for n, st in enumerate(self.steps):
            mark = "  <- loop starts" if self.loop_start == n else ""
            shown = {k: v for k, v in st.items() if prev.get(k) != v} if n else st
            lines.append(f"  step {n}: " + (", ".join(f"{k}={v}" for k, v in shown.items()) or "(no change)")
                         + mark)
            prev = st
        if self.final_inputs is not None:
            lines.append("  then the environment moves to " +
                         ", ".join(f"{k}={v}" for k, v in self.final_inputs.items()) +
                         ": no system move satisfies the guarantees above")
        if self.loop_start is not None:
            lines.append(f"  ... and repeats from step {self.loop_start} for ever")
        if self.truncated:
            lines.append("  (play cut short)")
        return "\n".join(lines)


def _core(game: Game, parts: tuple[Part, ...], kind: str, assignment: Mapping[str, bool],
          extra: Any) -> tuple[str, ...]:
    """A minimal set of parts that together have no solution under ``assignment`` (deletion-based)."""
    mgr = game.mgr
    enc = game.enc
    bdds = [mgr.cofactor(enc.formula(p.formula), assignment) for p in parts]
    base = mgr.cofactor(extra, assignment)
    keep = list(range(len(parts)))
    for idx in list(keep):
        trial = [k for k in keep if k != idx]
        u = base
        for k in trial:
            u &= bdds[k]
        if u == mgr.false:
            keep = trial
    enc.clear_cache()
    names = tuple(part_name(parts[k], kind, k) for k in keep)
    return names or ("the domains of the outputs",)


def build_witness(spec: GR1Spec, game: Game, counter: CounterStrategy, stats: Stats,
                  deadline: Deadline, max_steps: int = 200) -> Witness:
    """A short play that the environment wins, from an initial state where every choice loses."""
    mgr = game.mgr
    enc = game.enc
    env = EnvController(game, counter)
    x0 = env.initial()
    out_order = tuple(b for v in enc.outputs for b in reversed(v.bits))
    options = mgr.cofactor(game.theta_s, x0)
    values = enc.decode(x0, enc.inputs)
    if options == mgr.false:
        return Witness("initial", _core(game, spec.sys_init, "SYS_INIT", x0, enc.domains(enc.outputs, False)),
                       (values,))
    safe = _safety_region(game, stats, deadline)
    safe_options = mgr.cofactor(options & safe, x0)
    if safe_options == mgr.false:
        return _safety_witness(spec, game, safe, x0, options, stats, deadline, max_steps)
    y0 = _resist(game, safe_options, x0, env, out_order, primed=False)
    state = dict(x0, **y0)
    env.place(state)
    steps = [enc.decode(state, enc.inputs + enc.outputs)]
    seen = {(tuple(sorted(state.items())), env.goal, env.assumption): 0}
    goal = env.goal
    safe_next = game.prime(safe)
    for _ in range(max_steps):
        deadline.check()
        choice = env.choices()
        xn = _smallest(game, choice, tuple(b for v in enc.inputs for b in reversed(v.next_bits)))
        replies = mgr.cofactor(game.rho_s, dict(state, **xn))
        pref = replies & mgr.cofactor(safe_next, xn)
        yn = _resist(game, pref if pref != mgr.false else replies, dict(state, **xn), env,
                     tuple(b for v in enc.outputs for b in reversed(v.next_bits)), primed=True)
        goal = env.goal
        env.step(xn, yn)
        state = env.assignment or {}
        key = (tuple(sorted(state.items())), env.goal, env.assumption)
        steps.append(enc.decode(state, enc.inputs + enc.outputs))
        if key in seen:
            return Witness("liveness", (game.goal_names[goal],), tuple(steps[:-1]), seen[key],
                           fair=bool(spec.env_liveness))
        seen[key] = len(steps) - 1
    return Witness("liveness", (game.goal_names[goal],), tuple(steps), None, truncated=True,
                   fair=bool(spec.env_liveness))


def _resist(game: Game, options: Any, here: Mapping[str, bool], env: EnvController,
            order: tuple[str, ...], primed: bool, limit: int = 256) -> dict[str, bool]:
    """The system reply among ``options`` that keeps the environment's (level, layer) highest."""
    mgr = game.mgr
    enc = game.enc
    care = enc.next_outputs if primed else enc.cur_outputs
    best: tuple[tuple[int, int], dict[str, bool]] | None = None
    for n, a in enumerate(mgr.pick_iter(options, care)):
        if n >= limit:
            break
        if primed:
            nxt = dict(here, **a)
            cur = {enc.unprime_names[b]: v for b, v in nxt.items() if b in enc.unprime_names}
        else:
            cur = dict(here, **a)
        score = env.level(cur)
        key = tuple(a[b] for b in order)
        if best is None or score > best[0] or (score == best[0] and key < tuple(best[1][b] for b in order)):
            best = (score, a)
    assert best is not None, "a non-empty set of replies"
    return best[1]


def _safety_region(game: Game, stats: Stats, deadline: Deadline) -> Any:
    """Where the system can keep SYS_TRANS for ever (liveness ignored)."""
    z = game.dom
    while True:
        deadline.check()
        nz = z & game.cpre(game.prime(z), stats)
        if nz == z:
            return z
        z = nz


def _safety_witness(spec: GR1Spec, game: Game, safe: Any, x0: dict[str, bool], options: Any,
                    stats: Stats, deadline: Deadline, max_steps: int) -> Witness:
    mgr = game.mgr
    enc = game.enc
    layers = [game.dom & game.epre(mgr.false, stats)]
    while True:
        deadline.check()
        nxt = layers[-1] | (game.dom & game.epre(game.prime(layers[-1]), stats))
        if nxt == layers[-1]:
            break
        layers.append(nxt)

    def layer_of(a: Mapping[str, bool]) -> int:
        k = _first(mgr, tuple(layers), a)
        return len(layers) if k < 0 else k

    def pick_reply(opts: Any, here: Mapping[str, bool], primed: bool) -> dict[str, bool]:
        care = enc.next_outputs if primed else enc.cur_outputs
        best = None
        for n, a in enumerate(mgr.pick_iter(opts, care)):
            if n >= 256:
                break
            full = dict(here, **a)
            cur = ({enc.unprime_names[b]: v for b, v in full.items() if b in enc.unprime_names}
                   if primed else full)
            score = layer_of(cur)
            if best is None or score > best[0]:
                best = (score, a)
        assert best is not None
        return best[1]

    state = dict(x0, **pick_reply(options, x0, False))
    steps = [enc.decode(state, enc.inputs + enc.outputs)]
    in_order = tuple(b for v in enc.inputs for b in reversed(v.next_bits))
    for _ in range(max_steps):
        deadline.check()
        k = layer_of(state)
        target = game.prime(layers[k - 1]) if k > 0 else mgr.false
        ok = game.rho_e & mgr.or_forall(game.not_rho_s, target, enc.next_outputs)
        xn = _smallest(game, mgr.cofactor(ok, state), in_order)
        here = dict(state, **xn)
        replies = mgr.cofactor(game.rho_s, here)
        if replies == mgr.false:
            defeated = _core(game, spec.sys_trans, "Guarantee", here, enc.domains(enc.outputs, True))
            final = enc.decode(xn, enc.inputs, primed=True)
            return Witness("safety", defeated, tuple(steps), final_inputs=final)
        yn = pick_reply(replies, here, True)
        full = dict(here, **yn)
        state = {enc.unprime_names[b]: v for b, v in full.items() if b in enc.unprime_names}
        steps.append(enc.decode(state, enc.inputs + enc.outputs))
    return Witness("safety", ("SYS_TRANS",), tuple(steps), truncated=True)

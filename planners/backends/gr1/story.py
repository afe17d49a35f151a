"""The story of a lost game: the environment's winning play, shortest first, and the system's dilemma.

From an initial state where every system choice loses, the environment plays one of (tried in
this order):

- ``initial``: no initial system choice satisfies SYS_INIT (Slugs files).
- ``safety``: it forces, within ``k`` steps whatever the system does, a move after which no
  system move satisfies SYS_TRANS. The layers of its attractor to that are ``L_0 = epre(FALSE)``,
  ``L_(k+1) = L_k | epre(L_k')``; the play starts in the lowest layer an initial state allows,
  and the system's replies keep the layer as high as they can, so its ``k`` steps are the fewest
  the environment can force (the attractor of Zielonka's games; Bloem et al., JCSS 2012, sec. 6).
- ``dead end``: it forces, the same way, a state from which a goal cannot be reached even when
  everybody cooperates (``D = ~ mu R. EX(J | R')``, inside its winning region): the FOND dead end.
- ``liveness``: its counter-strategy (``counter.env_fixpoint``, R. Koenighofer, G. Hofferek,
  R. Bloem, FMCAD 2009) keeps a goal false for ever while meeting every fairness assumption; the
  play ends at the first repeated state, and the environment prefers moves that repeat one.

At every state of the play each system choice is told apart: not allowed (the elements that
forbid it), breaks (the environment can answer so that no system move is legal), dead end, or
loses (it stays in the environment's winning region). Plays are in terms of the game's values;
``explain`` renders them in the terms of the file.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass
from typing import Any, Callable, Mapping, Sequence

from adlne.limits import Deadline

from .counter import EnvController, env_fixpoint
from .cores import SubGames
from .arena import Game, Stats

TAKEN, NOT_ALLOWED, BREAKS, DEAD_END, LOSES, ESCAPES = (
    "taken", "not allowed", "breaks", "dead end", "loses", "escapes")


@dataclass(frozen=True)
class Choice:
    """One system choice at a state of the play, and what it meets."""

    outputs: Mapping[str, int]
    verdict: str
    elements: tuple[int, ...] = ()          # the elements that forbid it, or that the reply breaks
    reply: Mapping[str, int] | None = None  # the environment's answer that breaks it (next inputs)


@dataclass(frozen=True)
class Play:
    """The environment's winning play: full valuations step by step and every choice at each."""

    kind: str                                   # "initial", "safety", "dead end", "liveness"
    states: tuple[Mapping[str, int], ...]
    choices: tuple[tuple[Choice, ...], ...]     # per state (the first one marked ``taken``)
    loop_start: int | None = None               # liveness: the play repeats from this state
    final_inputs: Mapping[str, int] | None = None   # safety: the move no system choice can answer
    final_elements: tuple[int, ...] = ()        # safety / initial: what no system choice satisfies
    goal: int | None = None                     # the goal kept false or out of reach (index)
    truncated: bool = False


Candidates = Callable[[Mapping[str, int]], Sequence[Mapping[str, int]]]


class Teller:
    """Plays out the environment's win in the game of the elements ``keep`` of ``games``."""

    def __init__(self, games: SubGames, keep: frozenset[int], candidates: Candidates,
                 deadline: Deadline | None = None, max_steps: int = 60):
        self.games = games
        self.keep = keep
        self.g: Game = games.game_of(keep)
        self.candidates = candidates
        self.deadline = deadline or Deadline.never()
        self.max_steps = max_steps
        self.stats = Stats()
        g = self.g
        enc = g.enc
        self.in_next = tuple(b for v in enc.inputs for b in v.next_bits)
        self.in_cur = tuple(b for v in enc.inputs for b in v.bits)
        self.counter = env_fixpoint(g, self.stats, self.deadline)
        self.region = self.counter.region & g.dom
        self._dead: list[Any] | None = None
        self._into: Any = None

    # --- values and bits ---------------------------------------------------------------------
    def _values(self, bits: Mapping[str, bool]) -> dict[str, int]:
        enc = self.g.enc
        return enc.decode(bits, enc.inputs + enc.outputs)

    def _smallest(self, u: Any, order: tuple[str, ...]) -> dict[str, bool]:
        mgr = self.g.mgr
        out: dict[str, bool] = {}
        for b in order:
            zero = mgr.cofactor(u, {b: False})
            if zero != mgr.false:
                out[b], u = False, zero
            else:
                out[b], u = True, mgr.cofactor(u, {b: True})
        return out

    def _unprime(self, bits: Mapping[str, bool]) -> dict[str, bool]:
        names = self.g.enc.unprime_names
        return {names[b]: v for b, v in bits.items() if b in names}

    def _holds(self, u: Any, bits: Mapping[str, bool]) -> bool:
        return self.g.mgr.cofactor(u, bits) == self.g.mgr.true

    # --- the play ------------------------------------------------------------------------------
    def play(self) -> Play:
        """The shortest play of the first kind that applies (see the module docstring)."""
        g = self.g
        mgr = g.mgr
        no_init = g.theta_e & ~mgr.exist(g.enc.cur_outputs, g.theta_s & g.dom) & g.dom_inputs
        if no_init != mgr.false:
            x0 = self._smallest(no_init, self.in_cur)
            state = self._values(dict(x0, **{b: False for b in g.enc.cur_outputs}))
            blame = self._blame_init(x0)
            return Play("initial", (state,), ((),), final_elements=blame)
        safety = self._layers(mgr.false)
        if self._initial_layer(safety) is not None:
            return self._attractor_play("safety", safety)
        dead = self._dead_layers()
        if self._initial_layer(dead) is not None:
            return self._attractor_play("dead end", dead)
        return self._liveness_play()

    def _layers(self, base: Any) -> list[Any]:
        """``A_0 = base | epre(FALSE)``, ``A_(k+1) = A_k | epre(A_k')`` until it stops growing."""
        g = self.g
        layers = [g.dom & (base | g.epre(g.mgr.false, self.stats))]
        while True:
            self.deadline.check("telling the story")
            nxt = layers[-1] | (g.dom & g.epre(g.prime(layers[-1]), self.stats))
            if nxt == layers[-1]:
                return layers
            layers.append(nxt)

    def dead_ends(self) -> list[Any]:
        """Per goal: the states of the environment's region from which it can never hold again."""
        if self._dead is None:
            g = self.g
            mgr = g.mgr
            ex_ok = g.rho_e & g.rho_s
            has_move = mgr.exist(g.enc.next_inputs, g.rho_e)
            out = []
            for goal in g.goals:
                reach = mgr.false
                while True:
                    self.deadline.check("telling the story")
                    nxt = mgr.and_exists(ex_ok, goal | g.prime(reach), g.enc.next_bits) & g.dom
                    if nxt == reach:
                        break
                    reach = nxt
                out.append(g.dom & ~reach & has_move & self.region)
            self._dead = out
        return self._dead

    def _into_dead(self) -> Any:
        """The environment's moves after which every system reply is in a dead end."""
        if self._into is None:
            g = self.g
            mgr = g.mgr
            dead = mgr.false
            for d in self.dead_ends():
                dead |= d
            self._into = g.rho_e & mgr.or_forall(g.not_rho_s, g.prime(dead), g.enc.next_outputs) \
                if dead != mgr.false else mgr.false
        return self._into

    def _dead_layers(self) -> list[Any]:
        mgr = self.g.mgr
        base = mgr.false
        for d in self.dead_ends():
            base |= d
        if base == mgr.false:
            return [mgr.false]
        return self._layers(base)

    def _layer_of(self, layers: list[Any], bits: Mapping[str, bool]) -> int:
        for k, u in enumerate(layers):
            if self._holds(u, bits):
                return k
        return len(layers)

    def _initial_layer(self, layers: list[Any]) -> tuple[int, Any] | None:
        """The lowest layer ``k`` and the initial inputs from which every initial choice is in ``A_k``."""
        g = self.g
        mgr = g.mgr
        some = mgr.exist(g.enc.cur_outputs, g.theta_s & g.dom)
        for k, layer in enumerate(layers):
            bad = g.theta_e & g.dom_inputs & some & mgr.forall(g.enc.cur_outputs, ~(g.theta_s & g.dom) | layer)
            if bad != mgr.false:
                return k, bad
        return None

    def _attractor_play(self, kind: str, layers: list[Any]) -> Play:
        g = self.g
        mgr, enc = g.mgr, g.enc
        found = self._initial_layer(layers)
        assert found is not None
        x0 = self._smallest(found[1], self.in_cur)
        options = mgr.cofactor(g.theta_s & g.dom, x0)
        y0 = self._resist(options, lambda a: self._layer_of(layers, dict(x0, **a)), enc.cur_outputs)
        state = dict(x0, **y0)
        states, choices = [self._values(state)], [self._choices(None, state, y0)]
        for _ in range(self.max_steps):
            self.deadline.check("telling the story")
            k = self._layer_of(layers, state)
            if k == 0:
                j = self._dead_goal(state) if kind == "dead end" else None
                if j is not None:
                    return Play(kind, tuple(states), tuple(choices), goal=j)
                stuck = mgr.cofactor(g.rho_e & ~mgr.exist(enc.next_outputs, g.rho_s), state)
                if stuck == mgr.false:
                    break
                xn = self._smallest(stuck, self.in_next)
                final = enc.decode(xn, enc.inputs, primed=True)
                return Play("safety", tuple(states), tuple(choices),
                            final_inputs=final, final_elements=self._blame_next(dict(state, **xn)))
            target = g.prime(layers[k - 1]) if k > 0 else mgr.false
            ok = mgr.cofactor(g.rho_e & mgr.or_forall(g.not_rho_s, target, enc.next_outputs), state)
            if ok == mgr.false:
                break
            xn = self._smallest(ok, self.in_next)
            here = dict(state, **xn)
            replies = mgr.cofactor(g.rho_s, here)
            yn = self._resist(replies, lambda a: self._layer_of(layers, self._unprime(dict(here, **a))),
                              enc.next_outputs)
            prev = state
            state = self._unprime(dict(here, **yn))
            states.append(self._values(state))
            choices.append(self._choices(prev, state, self._unprime(yn)))
        return Play(kind, tuple(states), tuple(choices), truncated=True)

    def _dead_goal(self, bits: Mapping[str, bool]) -> int | None:
        for j, d in enumerate(self.dead_ends()):
            if self._holds(d, bits):
                return j
        return None

    def _liveness_play(self) -> Play:
        g = self.g
        mgr, enc = g.mgr, g.enc
        env = EnvController(g, self.counter)
        x0 = env.initial()
        options = mgr.cofactor(g.theta_s & g.dom, x0)
        y0 = self._resist(options, lambda a: env.level(dict(x0, **a)), enc.cur_outputs)
        state = dict(x0, **y0)
        env.place(state)
        states, choices = [self._values(state)], [self._choices(None, state, y0)]
        seen = {self._key(env): 0}
        goal: int = env.goal
        for _ in range(self.max_steps):
            self.deadline.check("telling the story")
            allowed = env.choices()
            best = None
            for n, xn in enumerate(mgr.pick_iter(allowed, enc.next_inputs)):
                if n >= 64:
                    break
                here = dict(state, **xn)
                replies = mgr.cofactor(g.rho_s, here)
                if replies == mgr.false:
                    continue
                trial = copy.copy(env)
                yn = self._resist(replies, lambda a: trial.level(self._unprime(dict(here, **a))),
                                  enc.next_outputs)
                trial.step(xn, yn)
                repeats = self._key(trial) in seen
                rank = (0 if repeats else 1, tuple(xn[b] for b in self.in_next))
                if best is None or rank < best[0]:
                    best = (rank, xn, yn, trial)
            if best is None:
                break
            _, xn, yn, env = best
            goal = env.goal
            prev = state
            state = dict(env.assignment or {})
            key = self._key(env)
            if key in seen:
                return Play("liveness", tuple(states), tuple(choices), loop_start=seen[key], goal=goal)
            states.append(self._values(state))
            choices.append(self._choices(prev, state, self._unprime(yn)))
            seen[key] = len(states) - 1
        return Play("liveness", tuple(states), tuple(choices), goal=goal, truncated=True)

    @staticmethod
    def _key(env: EnvController) -> tuple:
        return (tuple(sorted((env.assignment or {}).items())), env.goal, env.assumption)

    def _resist(self, options: Any, score: Callable[[dict[str, bool]], Any], care: tuple[str, ...],
                limit: int = 256) -> dict[str, bool]:
        """The choice in ``options`` with the highest ``score`` (ties: the smallest values)."""
        mgr = self.g.mgr
        best: tuple[Any, tuple, dict[str, bool]] | None = None
        for n, a in enumerate(mgr.pick_iter(options, care)):
            if n >= limit:
                break
            key = tuple(a[b] for b in care)
            s = score(a)
            if best is None or s > best[0] or (s == best[0] and key < best[1]):
                best = (s, key, a)
        assert best is not None, "a non-empty set of choices"
        return best[2]

    # --- what each choice meets ----------------------------------------------------------------
    def _choices(self, prev: Mapping[str, bool] | None, state: Mapping[str, bool],
                 taken: Mapping[str, bool]) -> tuple[Choice, ...]:
        """Every candidate system choice at ``state`` (reached from ``prev``), the taken one first."""
        g = self.g
        enc = g.enc
        here = self._values(state)
        x = {v.name: here[v.name] for v in enc.inputs}
        taken_y = enc.decode(taken, enc.outputs)
        out = [Choice(taken_y, TAKEN)]
        for y in self.candidates(here):
            if all(y.get(k) == v for k, v in taken_y.items()):
                continue
            out.append(self._choice(prev, x, dict(y)))
        return tuple(out)

    def _choice(self, prev: Mapping[str, bool] | None, x: Mapping[str, int], y: dict[str, int]) -> Choice:
        g = self.g
        mgr, enc = g.mgr, g.enc
        cur = enc.cube(dict(x, **y))
        if prev is None:
            if not self._holds(g.theta_s, cur):
                return Choice(y, NOT_ALLOWED, self._false_elements(cur, initial=True))
        else:
            trans = dict(prev, **{enc.prime_pairs[b]: v for b, v in cur.items()})
            if not self._holds(g.rho_s, trans):
                return Choice(y, NOT_ALLOWED, self._false_elements(trans, initial=False))
        stuck = mgr.cofactor(g.rho_e & ~mgr.exist(enc.next_outputs, g.rho_s), cur)
        if stuck != mgr.false:
            xn = self._smallest(stuck, self.in_next)
            return Choice(y, BREAKS, self._blame_next(dict(cur, **xn)), enc.decode(xn, enc.inputs, primed=True))
        if self._dead_goal(cur) is not None:
            return Choice(y, DEAD_END)
        into = mgr.cofactor(self._into_dead(), cur)
        if into != mgr.false:
            xn = self._smallest(into, self.in_next)
            return Choice(y, DEAD_END, (), enc.decode(xn, enc.inputs, primed=True))
        if self._holds(self.region, cur):
            return Choice(y, LOSES)
        return Choice(y, ESCAPES)

    def _false_elements(self, bits: Mapping[str, bool], initial: bool) -> tuple[int, ...]:
        """The kept elements whose SYS_INIT (or SYS_TRANS) parts are false at ``bits``."""
        mgr = self.g.mgr
        out = []
        for n in sorted(self.keep):
            u = self.games.element_init(n) if initial else self.games.element_trans(n)
            if mgr.cofactor(u, bits) == mgr.false:
                out.append(n)
        return tuple(out)

    def _blame_init(self, x0: Mapping[str, bool]) -> tuple[int, ...]:
        parts = [(n, self.games.element_init(n)) for n in sorted(self.keep)]
        return self._minimal_conflict(parts, self.games.base_init(), x0)

    def _blame_next(self, bits: Mapping[str, bool]) -> tuple[int, ...]:
        """A minimal set of kept elements that no next output satisfies after the move ``bits``."""
        parts = [(n, self.games.element_trans(n)) for n in sorted(self.keep)]
        return self._minimal_conflict(parts, self.games.base_trans(self.keep), bits)

    def _minimal_conflict(self, parts: list[tuple[int, Any]], base: Any,
                          bits: Mapping[str, bool]) -> tuple[int, ...]:
        mgr = self.g.mgr
        cof = [(n, mgr.cofactor(u, bits)) for n, u in parts]
        base = mgr.cofactor(base, bits)
        keep = list(range(len(cof)))
        for i in list(keep):
            trial = [k for k in keep if k != i]
            u = base
            for k in trial:
                u &= cof[k][1]
            if u == mgr.false:
                keep = trial
        return tuple(cof[k][0] for k in keep)

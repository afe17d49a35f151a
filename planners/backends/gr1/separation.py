"""Assumption checks: well-separation and vacuity of a GR(1) specification.

Well-separation (S. Maoz and J. O. Ringert, "On well-separation of GR(1) specifications", FSE
2016; Spectra's analyses): a specification is not well separated when the system can force the
environment to violate its own assumptions, so that it "wins" by making an ``Assume`` (or the
rest of ENV_TRANS) impossible or a ``Fairness`` never true, rather than by reaching its goals. The
check is a game: the specification with every goal replaced by FALSE and all of the system's
safety kept (its guarantees and its actions' preconditions), so the system can win it only
through the environment's failure. When it wins from an initial state, two more games say
how: without any Fairness (the environment fails only by having no legal move left: the play
to that state and the minimal ENV_TRANS parts that contradict there), and with one Fairness at
a time (the system keeps that one false for ever: the play and its cycle).

Vacuity (Spectra's vacuity checks), over the states reachable from the initial states under
ENV_TRANS and SYS_TRANS: a ``Guarantee`` that the other SYS_TRANS parts and ENV_TRANS imply on
every reachable transition; a ``Goal`` that holds in every reachable state or that another goal
implies there; an ``Assume`` that the rest of ENV_TRANS implies on every reachable transition
(it never forbids a move); a ``Fairness`` that always holds or that another one implies.
"""

from __future__ import annotations

import re
from dataclasses import replace
from typing import TYPE_CHECKING, Any, Mapping

from adlne.gr1spec import GR1Spec, Part
from adlne.limits import Deadline
from adlne.translate_gr1 import to_gr1
from planners.base import Finding
from planners.bdd.manager import Manager

from .cores import SubGames, model_elements, spec_elements
from .arena import Game, Stats, short_text
from .game import solve_game
from .strategy import Strategy, StrategyError

if TYPE_CHECKING:
    from adlne.model import Model

MAX_PLAY = 40


def assumption_findings(problem: Model | GR1Spec, options: Mapping[str, Any],
                        deadline: Deadline, levels: Mapping[str, int] | None = None) -> tuple[Finding, ...]:
    """The well-separation and vacuity warnings of a model or a specification.

    ``levels``: the variable order the answer's synthesis ended with (after its sifting); the
    checks' games then start in it, with no reordering of their own (``reorder=off``), instead
    of sifting again (fastslow_ICRA: about 0.17 s of CPU). The findings do not depend on it.
    """
    model = None if isinstance(problem, GR1Spec) else problem     # else a Model (not imported for a spec)
    spec = problem if model is None else to_gr1(model)
    elements = spec_elements(spec) if model is None else model_elements(model, spec)
    reorder = "off" if levels and options["reorder"] == "warmup" else options["reorder"]
    mgr = Manager(options["bdd"], reorder, levels=levels)
    games = SubGames(spec, elements, mgr, options["order"] == "heuristic", keep_cache=True)
    checks = _Checks(spec, model, games, deadline)
    return tuple(checks.separation() + checks.vacuity())


class _Checks:
    """The games and sets the checks share (one encoding)."""

    def __init__(self, spec: GR1Spec, model: Model | None, games: SubGames, deadline: Deadline):
        self.spec = spec
        self.model = model
        self.games = games
        self.g = games.game
        self.deadline = deadline
        self.stats = Stats()
        enc = self.g.enc
        self.env_parts = [enc.formula(p.formula) for p in spec.env_trans]
        self.sys_parts = [enc.formula(p.formula) for p in spec.sys_trans]
        self.fair = list(self.g.fairness) if spec.env_liveness else []
        self.goals = list(self.g.goals) if spec.sys_liveness else []
        enc.clear_cache()
        n_assume = len(model.assumptions) if model is not None else len(spec.env_trans)
        self.assume_index = list(range(len(spec.env_trans) - n_assume, len(spec.env_trans)))
        if model is not None:
            n_law4 = sum(1 for p in spec.sys_trans if p.origin.startswith("law 4:"))
            self.guarantee_index = list(range(n_law4, len(spec.sys_trans)))
        else:
            self.guarantee_index = list(range(len(spec.sys_trans)))

    # --- well-separation --------------------------------------------------------------------
    def _blocking_game(self, fairness: tuple[Any, ...]) -> Game:
        mgr = self.g.mgr
        return replace(self.g, goals=(mgr.false,), goal_names=("Goal: FALSE",),
                       fairness=fairness or (mgr.true,), fairness_names=("Fairness",) * max(len(fairness), 1))

    def _wins_initially(self, game: Game) -> tuple[Any, Any] | None:
        fix = solve_game(game, self.stats, self.deadline, stop_early=False)
        mgr = game.mgr
        bad = game.theta_e & game.theta_s & fix.winning & game.dom
        if bad == mgr.false:
            return None
        return fix, bad

    def separation(self) -> list[Finding]:
        """Warnings when the system can make the environment fail its assumptions."""
        if self._wins_initially(self._blocking_game(tuple(self.fair))) is None:
            return []
        out: list[Finding] = []
        safe = self._wins_initially(self._blocking_game(()))
        if safe is not None:
            out.append(self._deadlock_finding(*safe))
            return out
        for i, a in enumerate(self.fair):
            found = self._wins_initially(self._blocking_game((a,)))
            if found is not None:
                out.append(self._fairness_finding(i, *found))
        if not out:
            p = self.spec.env_liveness[0] if self.spec.env_liveness else None
            out.append(Finding("well-separation", "the system can force the environment to violate its "
                               "Fairness assumptions (no single one alone)",
                               *(self._where(p) if p is not None else ("", 0, 0))))
        return out

    def _where(self, p: Part) -> tuple[str, int, int]:
        return p.pos.file, p.pos.line, p.pos.col

    def _play(self, game: Game, fix: Any, bad: Any) -> tuple[list[dict[str, int]], int | None, dict | None]:
        """The system's blocking strategy from the smallest bad initial state: states, loop start, deadlock."""
        g = game
        mgr, enc = g.mgr, g.enc
        strategy = Strategy(self.spec, g, replace(fix, realizable=True), self.stats)
        x0 = mgr.pick_least(mgr.exist(enc.cur_outputs, bad), enc.cur_inputs)  # the same in any order
        ctl = strategy.controller()
        try:
            x = enc.decode(x0, enc.inputs)
            states = [dict(x, **ctl.step(x))]
            seen = {(tuple(sorted(states[0].items())), ctl.goal): 0}
            for _ in range(MAX_PLAY):
                self.deadline.check("checking well-separation")
                options = mgr.cofactor(g.rho_e, ctl.assignment or {})
                if options == mgr.false:
                    return states, None, states[-1]
                xn = mgr.pick_least(options, enc.next_inputs)
                nxt = enc.decode(xn, enc.inputs, primed=True)
                states.append(dict(nxt, **ctl.step(nxt)))
                key = (tuple(sorted(states[-1].items())), ctl.goal)
                if key in seen:
                    return states[:-1], seen[key], None
                seen[key] = len(states) - 1
        except StrategyError:
            pass
        return states, None, None

    def _shown(self, values: Mapping[str, int]) -> str:
        outs = {v.name for v in self.spec.outputs}
        parts = []
        for k, v in values.items():
            if k in outs and self.model is not None:
                name = self.spec.action_name(k, v) if v else "idle"
                parts.append(f"{k[4:] if k.startswith('act_') else k}: {name}")
            else:
                parts.append(f"{k} = {v}")
        return ", ".join(parts)

    def _deadlock_finding(self, fix: Any, bad: Any) -> Finding:
        game = self._blocking_game(())
        states, _, stuck = self._play(game, fix, bad)
        lines = [f"state {n + 1}: {self._shown(s)}" for n, s in enumerate(states)]
        blame: list[int] = []
        if stuck is not None:
            blame = self._env_conflict(stuck)
            lines.append("here the environment has no move that satisfies "
                         + "; ".join(self._part_text("ENV_TRANS", k) for k in blame))
        target = self.spec.env_trans[blame[0]] if blame else (self.spec.env_trans[0] if self.spec.env_trans else None)
        assumes = [k for k in blame if k in self.assume_index]
        what = (self._part_text("ENV_TRANS", assumes[0]) if assumes else "its transition assumptions (ENV_TRANS)")
        where = self._where(self.spec.env_trans[assumes[0]]) if assumes else \
            (self._where(target) if target is not None else ("", 0, 0))
        return Finding("well-separation", f"the system can force the environment into a state where it has no "
                       f"legal move, violating {what}: it would win by that, not by its goals", *where,
                       play=tuple(lines))

    def _fairness_finding(self, i: int, fix: Any, bad: Any) -> Finding:
        game = self._blocking_game((self.fair[i],))
        states, loop, stuck = self._play(game, fix, bad)
        lines = [f"state {n + 1}: {self._shown(s)}" + ("  <- the cycle starts here" if loop == n else "")
                 for n, s in enumerate(states)]
        if loop is not None:
            lines.append(f"and back to state {loop + 1}, for ever: the Fairness never holds")
        p = self.spec.env_liveness[i]
        name = self._name(p, "the Fairness" if self.model is not None else "ENV_LIVENESS")
        return Finding("well-separation", f"the system can keep {name} false for ever: it would win by "
                       "blocking it, not by its goals", *self._where(p), play=tuple(lines))

    def _env_conflict(self, state: Mapping[str, int]) -> list[int]:
        """A minimal set of ENV_TRANS parts with no next input at ``state`` (deletion)."""
        g = self.g
        mgr, enc = g.mgr, g.enc
        bits = enc.cube(state)
        cof = [mgr.cofactor(u, bits) for u in self.env_parts]
        base = enc.domains(enc.inputs, True)
        keep = list(range(len(cof)))
        for i in list(keep):
            trial = [k for k in keep if k != i]
            u = base
            for k in trial:
                u &= cof[k]
            if u == mgr.false:
                keep = trial
        return keep

    def _part_text(self, section: str, k: int) -> str:
        p = getattr(self.spec, section.lower())[k]
        if self.model is None:
            return self._name(p, section)
        return _adlne_name(p)

    def _name(self, p: Part, kind: str) -> str:
        """``Assume at line 9 (o' != r)``, or by its origin when it has no source line."""
        if p.pos.line > 0:
            return f"{kind} at line {p.pos.line} ({short_text(p.formula)})"
        return f"{kind} '{p.origin}' ({short_text(p.formula)})"

    # --- vacuity ------------------------------------------------------------------------------
    def reachable(self) -> Any:
        """States reachable from the initial states under ENV_TRANS and SYS_TRANS."""
        g = self.g
        mgr, enc = g.mgr, g.enc
        step = g.rho_e & g.rho_s
        reach = g.theta_e & g.theta_s & g.dom
        frontier = reach
        while frontier != mgr.false:
            self.deadline.check("computing the reachable states")
            img = g.prime(mgr.and_exists(frontier, step, enc.cur_bits)) & g.dom
            frontier = img & ~reach
            reach |= frontier
        return reach

    def vacuity(self) -> list[Finding]:
        """Vacuous guarantees, goals, assumptions and fairness assumptions.

        Each test is an implication (``Manager.implies``, no BDD built for it); the conjunction of
        all parts but one comes from prefix and suffix conjunctions, not one conjunction per part.
        """
        g = self.g
        mgr = g.mgr
        reach = self.reachable()
        if reach == mgr.false:
            return []
        out: list[Finding] = []
        steps = reach & g.rho_e
        others = _all_but_one(mgr, self.sys_parts, g.enc.domains(g.enc.outputs, True))
        for k in self.guarantee_index:
            if mgr.implies(steps & others[k], self.sys_parts[k]):
                out.append(self._vacuous("sys_trans", k, "Guarantee", "the other guarantees and the "
                                         "environment's transitions imply it on every reachable step"))
        moves = steps & g.rho_s
        for k, j_k in enumerate(self.goals):
            if mgr.implies(moves, j_k):
                out.append(self._vacuous("sys_liveness", k, "Goal", "it holds in every reachable state"))
                continue
            for j, j_j in enumerate(self.goals):
                if j != k and mgr.implies(reach & j_j, j_k) and not (mgr.implies(reach & j_k, j_j) and j > k):
                    other = self.spec.sys_liveness[j]
                    out.append(self._vacuous("sys_liveness", k, "Goal", f"the Goal at line {other.pos.line} "
                                             "implies it in every reachable state"))
                    break
        others = _all_but_one(mgr, self.env_parts, g.enc.domains(g.enc.inputs, True))
        for k in self.assume_index:
            if mgr.implies(reach & others[k], self.env_parts[k]):
                out.append(self._vacuous("env_trans", k, "Assume", "it never forbids a move the rest of the "
                                         "environment's transitions allow from a reachable state"))
        for k, a in enumerate(self.fair):
            if mgr.implies(reach, a):
                out.append(self._vacuous("env_liveness", k, "Fairness", "it holds in every reachable state"))
        return out

    def _vacuous(self, section: str, k: int, kind: str, why: str) -> Finding:
        p: Part = getattr(self.spec, section)[k]
        name = kind if self.model is not None else section.upper()
        return Finding(f"vacuous {name}", f"{self._name(p, name)} is vacuous: {why}", *self._where(p))



def _all_but_one(mgr: Manager, parts: list[Any], base: Any) -> list[Any]:
    """``base`` and every part but the ``k``-th, for each ``k``: a prefix times a suffix conjunction."""
    suffix = [mgr.true] * (len(parts) + 1)
    for k in range(len(parts) - 1, -1, -1):
        suffix[k] = parts[k] & suffix[k + 1]
    out, prefix = [], base
    for k, u in enumerate(parts):
        out.append(prefix & suffix[k + 1])
        prefix &= u
    return out


def _adlne_name(p: Part) -> str:
    """An ENV_TRANS part of the ADLnE translation in the file's terms (``translate_gr1`` origins)."""
    o = p.origin
    at = f" at line {p.pos.line}" if p.pos.line > 0 else ""
    m = re.match(r"law 2: frame of (\S+)$", o)
    if m:
        return f"the frame of {m.group(1)}{at} (it keeps its value unless an action that writes it is taken)"
    m = re.match(r"laws 2 and 5: \S+ = \d+ -> EFF\((.+)\) & FRAME", o)
    if m:
        return f"the effect of {m.group(1)}{at}"
    m = re.match(r"ENV tag (\S+): OR over (.+) of PRE", o)
    if m:
        return f"the actions of {m.group(1)} ({m.group(2)}){at}"
    m = re.match(r"inertia: (\S+)' =", o)
    if m:
        return f"{m.group(1)} never changes (no action writes it)"
    return f"{o}{at} ({short_text(p.formula)})"

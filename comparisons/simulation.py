"""Run controllers in the world of the reference semantics and count what happens (thesis 4.2.2).

Each run starts in a state that ``Init`` allows and goes on until every ``Goal`` has held (the
goal is reached) or the step cap. In each step the controller chooses (a classical plan may be
interrupted and replanned first, see ``controllers``), then the environment chooses among its
possible moves: uniformly at random (``env="uniform"``) or to make the controller fail
(``env="adversarial"``, see ``adversary``). A move after which a ``Guarantee`` is false is a
collision; the run goes on from there. Counted per controller: runs reaching the goal,
collisions (and runs with one), interrupts, replans, spatial steps (steps that move the system's
agent, or change a variable the system writes when no agent is declared), time steps and
planning time; and one shortest witness of a failure.
"""

from __future__ import annotations

import random
import time
from collections import Counter
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping

from adlne.errors import PlannersError
from adlne.model import Agent
from adlne.semantics import State

from .adversary import Adversary, Witness, shortest_failure
from .controllers import Controller
from .world import Choice, World

ENVIRONMENTS = ("uniform", "adversarial")
DEFAULT_MAX_STEPS = 500
SAMPLE_RUNS = 3  # runs kept whole for plots


@dataclass(frozen=True)
class Run:
    """One run kept whole (for plots): its states and the controller's choices."""

    states: tuple[State, ...]
    choices: tuple[Choice, ...]
    reached_goal: bool
    collisions: tuple[int, ...]  # steps (from 0) whose move broke a guarantee


@dataclass(frozen=True)
class SimulationStats:
    """What one controller did in ``runs`` runs."""

    backend: str
    kind: str                     # "plan" or "strategy"
    env: str
    runs: int
    goal_reached: int
    collisions: int               # moves that broke a guarantee, over all runs
    runs_with_collision: int
    interrupts: int
    replans: int                  # planning requests (the first plan of each run included)
    planning_calls: int           # requests that reached the planner (the rest were cached)
    failed_replans: int           # of those, requests that gave no plan (the controller waited)
    replan_timeouts: int          # of those, requests that ran out of time (asked again later)
    spatial_steps: int            # over all runs
    time_steps: int               # over all runs
    goal_spatial_steps: int       # over the runs that reached the goal
    goal_time_steps: int
    waits: int                    # steps in which the controller idled for want of a plan or move
    deadlocks: int                # runs that ended because the environment had no move
    step_cap_hits: int
    max_steps: int
    planning_seconds: float       # time in the planner during the runs
    strategy_seconds: float       # time to obtain the controller before the runs
    seconds: float                # wall time of the simulation
    seed: int
    broken: Mapping[str, int] = field(default_factory=dict)  # collisions per guarantee
    witness: Witness | None = None
    search_nodes: int = 0
    search_complete: bool = False
    samples: tuple[Run, ...] = ()

    @property
    def avg_spatial_steps(self) -> float | None:
        """Mean spatial steps of the runs that reached the goal."""
        return self.goal_spatial_steps / self.goal_reached if self.goal_reached else None

    @property
    def avg_time_steps(self) -> float | None:
        """Mean time steps of the runs that reached the goal."""
        return self.goal_time_steps / self.goal_reached if self.goal_reached else None


COUNTED = ("goal_reached", "collisions", "runs_with_collision", "interrupts", "replans", "spatial_steps",
           "time_steps", "goal_spatial_steps", "goal_time_steps", "waits", "deadlocks", "step_cap_hits",
           "planning_seconds")
"""The fields of ``SimulationStats`` that the runs add up (a ``Counter`` of them, ``broken`` apart)."""


def run_seed(seed: int, run: int) -> int:
    """The random seed of run number ``run`` (the same for every controller)."""
    return seed * 1_000_003 + run


def simulate(world: World, controller: Controller, runs: int, seed: int = 0, env: str = "uniform",
             max_steps: int = DEFAULT_MAX_STEPS, agents: tuple[Agent, ...] = (),
             strategy_seconds: float = 0.0, search_nodes: int = 20000, search_plans: int | None = 25,
             progress: Callable[[int, int], None] | None = None) -> SimulationStats:
    """``runs`` runs of ``controller`` in ``world``, and a search for the shortest failure.

    The search (``adversary.shortest_failure``) explores at most ``search_nodes`` nodes and asks
    a classical controller for at most ``search_plans`` new plans; with the uniform environment
    it runs after the runs, so that it reuses their plans. When it is cut short, the witness is
    the shortest failure seen in the runs.
    """
    if env not in ENVIRONMENTS:
        raise ValueError(f"env must be one of {', '.join(ENVIRONMENTS)}, not {env!r}")
    begin = time.perf_counter()
    starts = world.initial_states()
    if not starts:
        raise PlannersError(f"{world.model.file}: no state satisfies Init, so there is nothing to simulate")
    spatial = world.spatial_vars(agents)
    adversary = None
    search = None
    if env == "adversarial":
        search = shortest_failure(world, controller, starts, search_nodes, search_plans)
        adversary = Adversary(world, controller, search_nodes, search_plans)
        adversary.prime(starts, search)
    tally: Counter[str] = Counter(planning_seconds=0.0)
    broken: Counter[str] = Counter()
    observed: Witness | None = None
    samples: list[Run] = []
    every = max(1, runs // 100)
    for r in range(runs):
        rng = random.Random(run_seed(seed, r))
        s0 = adversary.start(starts, rng) if adversary is not None else rng.choice(starts)
        run, failure = _one_run(world, controller, s0, rng, adversary, max_steps, spatial, tally, broken)
        if failure is not None and (observed is None or failure.length < observed.length):
            observed = failure
        if len(samples) < SAMPLE_RUNS:
            samples.append(run)
        if progress is not None and ((r + 1) % every == 0 or r + 1 == runs):
            progress(r + 1, runs)
    assert set(tally) <= set(COUNTED), f"counted, but not a field of SimulationStats: {set(tally) - set(COUNTED)}"
    if search is None:
        search = shortest_failure(world, controller, starts, search_nodes, search_plans)
    witness = search.witness or observed
    return SimulationStats(
        backend=controller.name, kind=controller.kind, env=env, runs=runs,
        **{name: tally[name] for name in COUNTED}, planning_calls=controller.planning_calls,
        failed_replans=controller.failed_replans, replan_timeouts=controller.replan_timeouts,
        max_steps=max_steps, strategy_seconds=strategy_seconds, seconds=time.perf_counter() - begin, seed=seed,
        broken=dict(sorted(broken.items())), witness=witness, search_nodes=search.nodes,
        search_complete=search.complete, samples=tuple(samples))


def _one_run(world: World, controller: Controller, s0: State, rng: random.Random,
             adversary: Adversary | None, max_steps: int, spatial: tuple[str, ...],
             tally: Counter[str], broken_counts: Counter[str]) -> tuple[Run, Witness | None]:
    states: list[State] = [s0]
    choices: list[Choice] = []
    interrupts: list[bool] = []
    hits: list[int] = []
    failure: Witness | None = None
    s, memory = s0, controller.start(s0)
    seen = world.goals_met(s0)
    steps = moved = 0
    while seen != world.all_goals:
        if steps >= max_steps:
            tally["step_cap_hits"] += 1
            break
        decision = controller.decide(s, memory)
        tally.update(interrupts=decision.interrupted, replans=decision.replans,
                     planning_seconds=decision.planning_seconds, waits=decision.stuck)
        moves = world.moves(s, decision.choice)
        if not moves:
            tally["deadlocks"] += 1
            break
        if adversary is not None:
            s2 = adversary.pick(s, memory, seen, decision, moves, rng)
        else:
            s2 = moves[0] if len(moves) == 1 else rng.choice(moves)
        choices.append(decision.choice)
        interrupts.append(decision.interrupted)
        states.append(s2)
        broken = world.violations(s, s2)
        if broken:
            tally["collisions"] += 1
            broken_counts.update(_label(g) for g in broken)
            if not hits:
                failure = Witness("collision", world.explain(broken[0], s, s2), tuple(states),
                                  tuple(choices), tuple(interrupts), "simulation")
            hits.append(steps)
        steps += 1
        moved += any(s2[v] != s[v] for v in spatial)
        s, memory = s2, decision.memory
        seen |= world.goals_met(s2)
    reached = seen == world.all_goals
    tally.update(time_steps=steps, spatial_steps=moved, runs_with_collision=bool(hits))
    if reached:
        tally.update(goal_reached=1, goal_time_steps=steps, goal_spatial_steps=moved)
    return Run(tuple(states), tuple(choices), reached, tuple(hits)), failure


def _label(g: Any) -> str:
    where = f" (line {g.pos.line})" if g.pos.line else ""
    return f"{g.origin}{where}"


def witness_json(witness: Witness | None) -> dict[str, Any] | None:
    """A witness as JSON: each step's state, the system's actions, and whether it was an interrupt."""
    if witness is None:
        return None
    steps = []
    for i, choice in enumerate(witness.choices):
        steps.append({"t": i, "state": dict(witness.states[i]),
                      "actions": {t: a for t, a in choice if a is not None},
                      "interrupt": witness.interrupts[i]})
    return {"kind": witness.kind, "length": witness.length, "source": witness.source,
            "broken": witness.reason, "steps": steps, "final_state": dict(witness.states[-1])}


def stats_json(stats: SimulationStats) -> dict[str, Any]:
    """The ``simulation`` entry of one backend in ``planners compare --json``."""
    return {
        "kind": stats.kind, "env": stats.env, "runs": stats.runs, "seed": stats.seed,
        "goal_reached": stats.goal_reached, "collisions": stats.collisions,
        "runs_with_collision": stats.runs_with_collision, "interrupts": stats.interrupts,
        "replans": stats.replans, "planning_calls": stats.planning_calls,
        "failed_replans": stats.failed_replans, "replan_timeouts": stats.replan_timeouts,
        "spatial_steps": stats.spatial_steps, "time_steps": stats.time_steps,
        "avg_spatial_steps": _round(stats.avg_spatial_steps),
        "avg_time_steps": _round(stats.avg_time_steps),
        "waits": stats.waits, "deadlocks": stats.deadlocks, "step_cap": stats.max_steps,
        "step_cap_hits": stats.step_cap_hits,
        "planning_seconds": round(stats.planning_seconds, 6),
        "strategy_seconds": round(stats.strategy_seconds, 6),
        "seconds": round(stats.seconds, 6),
        "broken_guarantees": dict(stats.broken),
        "witness_search": {"nodes": stats.search_nodes, "complete": stats.search_complete},
        "witness": witness_json(stats.witness),
    }


def _round(x: float | None) -> float | None:
    return None if x is None else round(x, 3)


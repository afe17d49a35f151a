"""The ``sat`` backend: bounded planning as satisfiability (SAT on ``python-sat``, SMT on ``z3``).

The horizon grows one step at a time in one incremental solver (Kautz & Selman 1996; Rintanen,
Heljanko & Niemelä 2006): the first satisfiable horizon is the optimum (fewest steps, or fewest
∀-step parallel steps) and every smaller horizon has been refuted, either by the solver or,
below an admissible lower bound (the relaxed planning graph's goal level, or the count of
disjoint landmarks), without it. ``no_plan`` is answered only with a proof: the goal is
relaxed-unreachable, no loop-free path of the refuted length exists, or the refuted horizon
reaches the number of states of the task (counted explicitly when there are at most
``REACHABLE_LIMIT``, else bounded by the sizes of the variables); otherwise the answer is
``unknown`` (or ``timeout``) with the horizon reached. Counters are abstracted away first
(``abstraction``) and the plan is replayed with them.

    planners solve examples/vault.adl --backend sat [--opt encoding=smt] [--opt steps=parallel]
"""

from __future__ import annotations

from types import MappingProxyType

import logging
import math
import time
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping

from adlne.errors import BackendError, OptionError, TooLargeError
from adlne.expr import eval_int, holds
from adlne.grounding import apply, goal_relaxed_reachable, ground, mutex_groups
from adlne.grounding.ground import check_classical
from adlne.grounding.initial import classical_initial
from adlne.grounding.relaxed import relaxed_levels
from adlne.grounding.task import GroundTask
from adlne.limits import Deadline
from adlne.model import Model
from planners.base import Capabilities, Option, Result, Status, parse_bool

from .abstraction import abstract_counters, replay
from .eliminate import eliminate_actions
from .encode import AMO_ENCODINGS, ORDERS, Encoding
from .landmarks import Landmarks, best_lmcut_landmarks, find_landmarks
from .redundancy import redundant_pairs
from .smt import SmtEncoding
from .smt import classical_actions as smt_actions

log = logging.getLogger(__name__)

# pysat solvers that solve incrementally under assumptions (kissat does not)
SOLVERS = ("cadical103", "cadical153", "cadical195", "glucose3", "glucose4", "glucose42", "gluecard3",
           "gluecard4", "lingeling", "maplechrono", "maplecm", "maplesat", "mergesat3", "minicard",
           "minisat22", "minisatgh")
STATIC_WORLD = "none: the environment was assumed static"
LOOPFREE_AUTO_ATOMS = 400
SATISFICING_OPEN, SATISFICING_RATE, SATISFICING_BUDGET = 4, 1.4, 2000   # steps=exists horizons
REACHABLE_LIMIT = 2000  # count the reachable states of tasks this small (a complete horizon bound)


def _horizon(text: str) -> int:
    value = int(text)
    if value < 0:
        raise ValueError("a horizon is not negative")
    return value


@dataclass
class _Run:
    """What one horizon loop found."""

    status: Status
    horizon: int
    plan: tuple[str, ...] | None = None
    states: list[dict[str, int]] = field(default_factory=list)
    info: dict[str, Any] = field(default_factory=dict)


class SATBackend:
    """Bounded SAT/SMT planning on the classical reading (spec section 7), provably shortest plans."""

    name = "sat"
    description = "bounded planning as SAT (python-sat, sequential or ∀-step) or SMT (z3, lifted)"
    capabilities = Capabilities(environment=False, nondeterminism=False, integers=True, costs=False,
                                determinises=True)
    options: Mapping[str, Option] = MappingProxyType({
        "encoding": Option("sat", str, "sat: grounded atoms in python-sat; "
                           "smt: lifted bounded integers in z3", ("sat", "smt")),
        "steps": Option("sequential", str, "sequential: one action per step (shortest plan); "
                        "parallel: ∀-step sets of independent actions (fewest parallel steps); "
                        "exists: ∃-step sets that run in one fixed order (satisficing: a plan "
                        "fast, its length not minimised)", ("sequential", "parallel", "exists")),
        "solver": Option("cadical195", str, "the pysat solver (incremental ones)", SOLVERS),
        "max_horizon": Option(500, _horizon, "give up (unknown) after this horizon"),
        "determinisation": Option("first", str, "first outcome, or one action a#k per outcome",
                                  ("first", "all", "all-outcomes")),
        "landmarks": Option(True, parse_bool, "sequential: skip the horizons below the landmark bound "
                            "and add landmark-count constraints"),
        "lmcut": Option(True, parse_bool, "sequential, with landmarks: the cuts of LM-cut (unit costs) "
                        "as the disjoint landmarks when they are more than the back-chained ones"),
        "redundancy": Option(False, parse_bool, "sequential: no operator right after one it composes "
                             "with into one operator or nothing (no shortest plan has such a pair)"),
        "abstraction": Option(True, parse_bool, "plan without counter variables first, then replay "
                              "the plan with them"),
        "loopfree": Option("auto", str, "loop-free path constraints that prove no_plan: on (from the "
                           "start), off, auto (added once the horizon passes twice the lower bound + 8, "
                           f"tasks of at most {LOOPFREE_AUTO_ATOMS} atoms)", ("auto", "on", "off")),
        "amo": Option("ladder", str, "at-most-one encoding of pysat.card", tuple(AMO_ENCODINGS)),
        "relevance": Option(True, parse_bool, "drop the operators and atoms no goal needs "
                            "(backward relevance analysis) before encoding"),
        "mutexes": Option(True, parse_bool, "encoding=sat: the mutex groups of invariant synthesis "
                          "as at-most-one constraints at every step"),
        "implied": Option(True, parse_bool, "encoding=sat: leave out the delete clauses and the "
                          "frame disjuncts that the groups imply (the same plans, O(N) clauses per step "
                          "where a group of N atoms had O(N^2))"),
        "stable": Option(True, parse_bool, "CaDiCaL solvers in stable mode only (option stabilizeonly: "
                         "no restarts; the vault with 150 cabinets: 1.2 s of solving against 7.9 s)"),
        "order": Option("off", str, "sequential: commuting operators in index order, so one "
                        "ordering of each set of interchangeable plans is searched: lex (the "
                        "lexicographic normal form), adjacent (adjacent pairs only), off", ORDERS),
    })  # frozen: shared by every instance, never mutated

    def _solve(self, model: Model, options: Mapping[str, Any], limit: Deadline) -> Result:
        start = time.perf_counter()
        if options["encoding"] == "smt" and options["steps"] != "sequential":
            raise OptionError(f"steps={options['steps']} needs encoding=sat (the SMT encoding is "
                              "sequential)")
        check_classical(model)
        details: dict[str, Any] = {"encoding": options["encoding"], "steps_semantics": options["steps"]}
        if model.has_environment:
            details["guarantee"] = STATIC_WORLD
        seconds = {"grounding": 0.0, "encoding": 0.0, "solving": 0.0}
        details["seconds"] = seconds
        initial, open_vars = classical_initial(model)
        abstraction = None
        if options["abstraction"]:
            abstraction = abstract_counters(model, initial, options["determinisation"])
        target = abstraction.model if abstraction is not None else model
        run = self._attempt(target, options, limit, details, seconds, 0)
        if abstraction is not None:
            info: dict[str, Any] = {"counters": list(abstraction.counters)}
            details["abstraction"] = info
            if run.plan is not None:
                why, full = replay(abstraction, run.plan, run.states)
                if why is None:
                    run.states = full
                    info["replay"] = "the plan keeps every condition of the counters"
                else:
                    info["replay"] = why
                    info["fallback"] = f"planned again on the full model from horizon {run.horizon}"
                    run = self._attempt(model, options, limit, details, seconds, run.horizon)
        details.update(run.info)
        details["horizon"] = run.horizon
        if abstraction is not None:
            # the abstraction has no environment and starts from the initial state itself
            lost = [f"Init leaves {n} open: fixed to its smallest allowed value {initial[n]}"
                    for n in open_vars]
            if model.env_tags or model.inputs or model.assumptions or model.fairness:
                lost.append("environment frozen: ENV actions never fire; inputs keep their initial "
                            "values; Assume and Fairness ignored")
            details["notes"] = lost + [n for n in details.get("notes", []) if n not in lost]
        cost = None
        if run.plan is not None:
            cost = sum(_step_cost(model, n, run.states[t], run.states[t + 1]) for t, n in enumerate(run.plan))
        return Result(run.status, self.name, plan=run.plan,
                      length=len(run.plan) if run.plan is not None else None, cost=cost,
                      seconds=time.perf_counter() - start, details=details, file=model.file,
                      optimal="length" if run.plan is not None and details.get("optimal") ==
                      "shortest plan (fewest actions)" else None)

    # --- one horizon loop on one model ---------------------------------------------------------
    def _attempt(self, model: Model, options: Mapping[str, Any], limit: Deadline,
                 details: dict[str, Any], seconds: dict[str, float], first: int) -> _Run:
        parallel = options["steps"] != "sequential"
        deadline = limit.at
        t0 = time.perf_counter()
        task: GroundTask | None = None
        landmarks: Landmarks | None = None
        bound, source = 0, "none"
        if options["encoding"] == "sat" or options["landmarks"]:
            try:
                task = ground(model, options["determinisation"], costs=False, deadline=limit,
                              relevance=options["relevance"])
            except TooLargeError:
                if options["encoding"] == "sat":
                    raise
                task = None   # the lifted encoding needs no grounding: plan without landmarks
                details["landmarks"] = "none: the task is too large to ground"
        if task is not None:
            details.update(atoms=len(task.atoms), operators=len(task.operators), notes=list(task.notes))
            if not goal_relaxed_reachable(task):
                seconds["grounding"] += time.perf_counter() - t0
                return _Run(Status.NO_PLAN, 0, info={
                    "proof": "the goal is unreachable even with deletes ignored (relaxed reachability)"})
            bound, source = relaxed_levels(task).goal_level(task) or 0, "relaxed planning graph"
            if options["landmarks"] and not parallel:
                landmarks = find_landmarks(task)
                cuts = (best_lmcut_landmarks(task, deadline=limit, beat=landmarks.bound)
                        if options["lmcut"] else None)
                if cuts is not None and len(cuts) > landmarks.bound:
                    landmarks = Landmarks(landmarks.sets + cuts, cuts)
                    info_cuts = f"{len(cuts)} disjoint action landmarks (the cuts of LM-cut)"
                else:
                    info_cuts = f"{landmarks.bound} disjoint action landmarks"
                if landmarks.bound > bound:
                    bound, source = landmarks.bound, info_cuts
        seconds["grounding"] += time.perf_counter() - t0
        if first > bound:
            bound, source = first, "horizons refuted on the counter abstraction"
        info: dict[str, Any] = {"lower_bound": {"value": bound, "source": source}}
        determinisation = "first" if options["determinisation"] == "first" else "all"
        if options["encoding"] == "sat":
            assert task is not None
            info["solver"] = options["solver"]
            states = _state_bound(task)
            counter = lambda: _reachable_count(task, REACHABLE_LIMIT)  # noqa: E731
            small = len(task.atoms) <= LOOPFREE_AUTO_ATOMS
            known = {frozenset(g) for g in task.groups}   # already exactly-one at every step
            mutexes = tuple(g for g in mutex_groups(task, limit) if g not in known) if options["mutexes"] else ()
            info["mutex_groups"] = len(mutexes)
            redundant: dict[int, frozenset[int]] = {}
            if options["redundancy"] and not parallel:
                usable = {j for j, level in enumerate(relaxed_levels(task).ops) if level is not None}
                redundant = redundant_pairs(task, usable, mutexes, limit)
                info["redundant_pairs"] = sum(map(len, redundant.values()))
            enc: Any = Encoding(task, options["solver"], parallel, options["amo"], landmarks,
                                options["loopfree"] == "on", mutexes, options["order"],
                                exists=options["steps"] == "exists", redundant=redundant,
                                implied=options["implied"], stable=options["stable"])
            extract: Callable[[int], tuple[tuple[str, ...], list[dict[str, int]]]] = \
                lambda h: _sat_plan(enc, options["steps"], info, model, determinisation, limit, h)
        else:
            initial, open_vars = classical_initial(model)
            import z3
            info["solver"] = "z3 " + ".".join(map(str, z3.get_version()))
            if open_vars and task is None:
                info["notes"] = [f"Init leaves {n} open: fixed to {initial[n]}" for n in open_vars]
            groups = _action_landmarks(task, landmarks) if landmarks is not None else ()
            earliest: dict[str, int] = {}
            if task is not None:
                levels = relaxed_levels(task)
                for j, op in enumerate(task.operators):
                    if levels.ops[j] is not None:
                        earliest[op.action] = min(earliest.get(op.action, levels.ops[j]), levels.ops[j])
                for label in {ca.label for ca in smt_actions(model, determinisation)} - earliest.keys():
                    earliest[label] = 1 << 30  # no operator of it is relaxed-reachable
            enc = SmtEncoding(model, initial, determinisation, options["loopfree"] == "on", groups, earliest)
            states = 1
            for v in enc.dynamic:
                states = min(states * v.size, 1 << 62)
            small = True
            counter = None
            extract = lambda h: _smt_plan(enc, info)
        try:
            if options["steps"] == "exists":
                run = self._loop_satisficing(enc, options, deadline, info, bound, states, extract)
            else:
                run = self._loop(enc, options, deadline, info, bound, states, extract, small, counter)
        finally:
            seconds["encoding"] += enc.seconds_encoding
            seconds["solving"] += enc.seconds_solving
            variables, clauses = enc.size()
            info["variables"] = variables
            info["clauses" if options["encoding"] == "sat" else "assertions"] = clauses
            enc.close()
        return run

    def _loop(self, enc: Any, options: Mapping[str, Any], deadline: float | None, info: dict[str, Any],
              bound: int, states: int, extract: Callable[[int], Any], small: bool,
              counter: Callable[[], int | None] | None = None) -> _Run:
        """Grow the horizon until a plan, a proof that none exists, the limit or the deadline.

        ``counter`` counts the reachable states (None when there are too many); it is called once,
        when a horizon of at least 8 is refuted.
        """
        max_horizon = options["max_horizon"]
        loopfree_from = max(2 * bound, bound + 8) if options["loopfree"] == "auto" and small else None
        refuted = 0
        if bound > states - 1:
            return _Run(Status.NO_PLAN, bound, info={**info, "proof": (
                f"every plan has at least {bound} steps, more than a loop-free path through at most "
                f"{states} states has")})
        for horizon in range(0, max_horizon + 1):
            while enc.horizon < horizon:
                if deadline is not None and time.perf_counter() > deadline:
                    return self._timeout(info, horizon - 1)
                enc.extend()
            if horizon < bound:
                continue
            found = enc.solve([enc.goal_literal(horizon)], deadline)
            if found is None:
                return self._timeout(info, horizon)
            if found:
                info["refuted_horizons"] = {"by_solver": refuted, "below_lower_bound": bound}
                plan, states_seen = extract(horizon)
                return _Run(Status.PLAN, horizon, plan, states_seen, info)
            enc.refute(horizon)
            refuted += 1
            if counter is not None and horizon >= 8:
                count, counter = counter(), None
                if count is not None and count < states:
                    states = count
                    info["reachable_states"] = count
            if horizon >= states - 1:
                what = "reachable states" if "reachable_states" in info else "states"
                return _Run(Status.NO_PLAN, horizon, info={**info, "proof": (
                    f"every horizon up to {horizon} is refuted and the task has at most {states} "
                    f"{what}, so no loop-free plan is longer")})
            if enc.lam is None and loopfree_from is not None and horizon >= loopfree_from:
                enc.enable_loopfree()
            if enc.lam is not None:
                path = enc.solve([enc.lam], deadline)
                if path is None:
                    return self._timeout(info, horizon)
                if not path:
                    return _Run(Status.NO_PLAN, horizon, info={**info, "proof": (
                        f"every horizon up to {horizon} is refuted and no loop-free path has {horizon} "
                        f"steps, so no longer plan exists")})
        return _Run(Status.UNKNOWN, max_horizon, info={
            **info, "reason": f"no plan up to the horizon {max_horizon} (max_horizon); "
                              f"not proven unsolvable"})

    def _loop_satisficing(self, enc: Any, options: Mapping[str, Any], deadline: float | None,
                          info: dict[str, Any], bound: int, states: int, extract: Callable[[int], Any]
                          ) -> _Run:
        """Any plan, without refuting every horizon below it: a simplified form of Madagascar's
        algorithm B (Rintanen 2012, "Planning as satisfiability: heuristics"): up to
        ``SATISFICING_OPEN`` horizons, growing geometrically by ``SATISFICING_RATE``, share
        rounds of a conflict budget that grows by half each round; a refuted horizon leaves the
        pool and the next larger one joins it. Steps may be empty, so refuting ``h`` refutes every
        plan of at most ``h`` actions: past the number of states, that proves ``no_plan``."""
        max_horizon = options["max_horizon"]
        pool: list[int] = []
        nxt, budget, rounds = bound, SATISFICING_BUDGET, 0
        refuted: list[int] = []
        while pool or nxt <= max_horizon:
            while len(pool) < SATISFICING_OPEN and nxt <= max_horizon:
                while enc.horizon < nxt:
                    if deadline is not None and time.perf_counter() > deadline:
                        return self._timeout(info, enc.horizon)
                    enc.extend()
                pool.append(nxt)
                nxt = max(nxt + 1, math.ceil(nxt * SATISFICING_RATE))
            rounds += 1
            for h in list(pool):
                found = enc.solve_budget([enc.goal_literal(h)], deadline, budget)
                if found is None and deadline is not None and time.perf_counter() > deadline:
                    return self._timeout(info, h)
                if found:
                    info["horizons"] = {"refuted": refuted, "open": [x for x in pool if x != h],
                                        "rounds": rounds}
                    plan, states_seen = extract(h)
                    return _Run(Status.PLAN, h, plan, states_seen, info)
                if found is False:
                    enc.refute(h)
                    refuted.append(h)
                    pool.remove(h)
                    if h >= states - 1:
                        return _Run(Status.NO_PLAN, h, info={**info, "proof": (
                            f"no plan of at most {h} steps (∃-step, steps may be empty) and the task "
                            f"has at most {states} states, so no loop-free plan is longer")})
            budget += budget // 2
        return _Run(Status.UNKNOWN, max_horizon, info={
            **info, "reason": f"no plan up to the horizon {max_horizon} (max_horizon); "
                              f"not proven unsolvable"})

    @staticmethod
    def _timeout(info: dict[str, Any], horizon: int) -> _Run:
        h = max(horizon, 0)
        return _Run(Status.TIMEOUT, h, info={**info, "reason": f"time limit reached at horizon {h}"})


def _state_bound(task: GroundTask) -> int:
    """An upper bound on the number of states: the product of group sizes times 2^(other atoms)."""
    in_group = {a for g in task.groups for a in g}
    bits = len(task.atoms) - len(in_group)
    if bits + sum(math.log2(len(g)) for g in task.groups if g) > 62:
        return 1 << 62
    total = 1 << bits
    for g in task.groups:
        total *= max(len(g), 1)
    return total


def _reachable_count(task: GroundTask, limit: int) -> int | None:
    """The number of states reachable from the initial one, or None past ``limit`` states."""
    from adlne.grounding import applicable
    seen = {task.initial}
    stack = [task.initial]
    while stack:
        s = stack.pop()
        for op in task.operators:
            if applicable(op, s):
                s2 = apply(op, s)
                if s2 not in seen:
                    if len(seen) >= limit:
                        return None
                    seen.add(s2)
                    stack.append(s2)
    return len(seen)


def _action_landmarks(task: GroundTask | None, landmarks: Landmarks) -> tuple[frozenset[str], ...]:
    """Landmarks as sets of plan names with pairwise disjoint names (for the lifted encoding)."""
    if task is None:
        return ()
    chosen: list[frozenset[str]] = []
    taken: set[str] = set()
    sets = sorted((frozenset(task.operators[j].action for j in s) for s in landmarks.sets),
                  key=lambda s: (len(s), sorted(s)))
    for names in sets:
        if not (names & taken):
            chosen.append(names)
            taken |= names
    return tuple(chosen)


def _step_cost(model: Model, name: str, s: Mapping[str, int], s2: Mapping[str, int]) -> int:
    action = model.action[name.split("#")[0]]
    return eval_int(action.cost, s) + sum(p.weight for p in model.penalties if holds(p.formula, s2))


def _sat_plan(enc: Encoding, semantics: str, info: dict[str, Any], model: Model, determinisation: str,
              limit: Deadline, horizon: int) -> tuple[tuple[str, ...], list[dict[str, int]]]:
    """The plan of the last model, and its states replayed on ``model`` by the reference semantics
    (the grounded task keeps only the atoms relevant to the goal); a satisficing (∃-step) plan
    loses the actions it does not need first."""
    task = enc.task
    steps = enc.plan_steps(horizon)
    if semantics == "exists":
        info["parallel_steps"] = [[task.operators[j].action for j in ops] for ops in steps]
        found = [j for ops in steps for j in ops]
        kept = eliminate_actions(task, found, limit)
        info["eliminated_actions"] = len(found) - len(kept)
        steps = [[j] for j in kept]
    plan: list[str] = []
    listed = []
    for t, ops in enumerate(steps):
        for j in ops:
            op = task.operators[j]
            plan.append(op.action)
            listed.append([t, op.action])
    info["steps"] = listed
    if semantics == "parallel":
        info["parallel_steps"] = [[task.operators[j].action for j in ops] for ops in steps]
    if semantics == "exists":
        info["optimal"] = ("none: fewest ∃-step parallel steps in the operators' index order "
                           "(satisficing; the number of actions is not minimised)")
    elif semantics == "parallel":
        info["optimal"] = "fewest ∀-step parallel steps (the number of actions is not minimised)"
    else:
        info["optimal"] = "shortest plan (fewest actions)"
    info["operators_used"] = [task.operators[j].name for ops in steps for j in ops]
    return tuple(plan), _replay_states(model, plan, determinisation)


def _replay_states(model: Model, plan: list[str], determinisation: str) -> list[dict[str, int]]:
    """The model states along ``plan`` from the classical initial state."""
    from adlne.semantics.classical import ClassicalStepper
    from adlne.semantics.state import classical_initial_state

    stepper = ClassicalStepper(model, "first" if determinisation == "first" else "all-outcomes")
    state, _ = classical_initial_state(model)
    states = [dict(state)]
    for name in plan:
        nxt = stepper.step(state, stepper.by_name[name])
        if nxt is None:
            raise BackendError(f"the SAT plan's step {len(states)} ({name}) does not apply in the model")
        state = nxt
        states.append(dict(state))
    return states


def _smt_plan(enc: SmtEncoding, info: dict[str, Any]) -> tuple[tuple[str, ...], list[dict[str, int]]]:
    import z3
    names = enc.plan_actions()
    m = enc.solver.model()
    states = []
    for t in range(enc.horizon + 1):
        s = dict(enc.static)
        for v in enc.dynamic:
            val = m.eval(enc.layers[t][v.name], model_completion=True)
            s[v.name] = (1 if z3.is_true(val) else 0) if v.is_bool else val.as_long()
        states.append(s)
    info["steps"] = [[t, n] for t, n in enumerate(names)]
    info["optimal"] = "shortest plan (fewest actions)"
    return tuple(names), states

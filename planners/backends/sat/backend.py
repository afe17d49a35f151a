"""The ``sat`` backend: bounded planning as satisfiability (SAT on ``python-sat``, SMT on ``z3``).

The horizon grows one step at a time in one incremental solver (Kautz & Selman 1996; Rintanen,
Heljanko & Niemelä 2006): the first satisfiable horizon is the optimum (fewest steps, or fewest
∀-step parallel steps) and every smaller horizon has been refuted, either by the solver or,
below an admissible lower bound (the relaxed planning graph's goal level, or the count of
disjoint landmarks), without it. ``no_plan`` is answered only with a proof: the goal is
relaxed-unreachable, no loop-free path of the refuted length exists, or the refuted horizon
reaches the number of states of the task; otherwise the answer is ``unknown`` (or ``timeout``)
with the horizon reached.
"""

from __future__ import annotations

import logging
import math
import time
from typing import Any, Mapping

from adlne.errors import OptionError
from adlne.expr import eval_int, holds
from adlne.grounding import apply, atoms_to_state, goal_relaxed_reachable, ground
from adlne.grounding.initial import classical_initial
from adlne.grounding.relaxed import relaxed_levels
from adlne.model import Model
from planners.base import Capabilities, Option, Result, Status, parse_bool

from .encode import AMO_ENCODINGS, Encoding
from .landmarks import find_landmarks
from .smt import SmtEncoding

log = logging.getLogger(__name__)

# pysat solvers that solve incrementally under assumptions (kissat does not)
SOLVERS = ("cadical103", "cadical153", "cadical195", "glucose3", "glucose4", "glucose42", "gluecard3",
           "gluecard4", "lingeling", "maplechrono", "maplecm", "maplesat", "mergesat3", "minicard",
           "minisat22", "minisatgh")
STATIC_WORLD = "none: the environment was assumed static"


def _horizon(text: str) -> int:
    value = int(text)
    if value < 0:
        raise ValueError("a horizon is not negative")
    return value


class SATBackend:
    """Bounded SAT/SMT planning on the classical reading (spec section 7), provably shortest plans."""

    name = "sat"
    description = "bounded planning as SAT (python-sat, sequential or ∀-step) or SMT (z3, lifted)"
    capabilities = Capabilities(environment=False, nondeterminism=False, integers=True, costs=False,
                                optimal=True, determinises=True)
    options: Mapping[str, Option] = {
        "encoding": Option("sat", str, "sat: grounded atoms in python-sat; smt: lifted bounded integers in z3",
                           ("sat", "smt")),
        "steps": Option("sequential", str, "sequential: one action per step (shortest plan); "
                        "parallel: ∀-step sets of independent actions (fewest parallel steps)",
                        ("sequential", "parallel")),
        "solver": Option("cadical195", str, "the pysat solver (incremental ones)", SOLVERS),
        "max_horizon": Option(500, _horizon, "give up (unknown) after this horizon"),
        "determinisation": Option("first", str, "first outcome, or one action a#k per outcome",
                                  ("first", "all", "all-outcomes")),
        "landmarks": Option(True, parse_bool, "sequential SAT: start at the landmark bound and add "
                            "landmark-count constraints"),
        "loopfree": Option("auto", str, "loop-free path constraints to prove no_plan: on, off, "
                           "auto (on for tasks of at most 400 atoms)", ("auto", "on", "off")),
        "amo": Option("ladder", str, "at-most-one encoding of pysat.card", tuple(AMO_ENCODINGS)),
    }

    def _solve(self, model: Model, options: Mapping[str, Any], timeout: float | None) -> Result:
        start = time.perf_counter()
        deadline = start + timeout if timeout is not None else None
        if options["encoding"] == "smt" and options["steps"] == "parallel":
            raise OptionError("steps=parallel needs encoding=sat (the SMT encoding is sequential)")
        details: dict[str, Any] = {"encoding": options["encoding"], "steps_semantics": options["steps"]}
        if model.has_environment:
            details["guarantee"] = STATIC_WORLD
        if options["encoding"] == "smt":
            return self._run_smt(model, options, deadline, start, details)
        return self._run_sat(model, options, deadline, start, details)

    # --- SAT ---------------------------------------------------------------------------------
    def _run_sat(self, model: Model, options: Mapping[str, Any], deadline: float | None, start: float,
                 details: dict[str, Any]) -> Result:
        task = ground(model, options["determinisation"], costs=False)
        seconds = {"grounding": time.perf_counter() - start, "encoding": 0.0, "solving": 0.0}
        details.update(solver=options["solver"], atoms=len(task.atoms), operators=len(task.operators),
                       notes=list(task.notes), seconds=seconds)
        if not goal_relaxed_reachable(task):
            details.update(proof="the goal is unreachable even with deletes ignored (relaxed reachability)",
                           horizon=0)
            return self._result(model, Status.NO_PLAN, start, details)
        parallel = options["steps"] == "parallel"
        levels = relaxed_levels(task)
        bound, source = levels.goal_level(task) or 0, "relaxed planning graph"
        landmarks = None
        if options["landmarks"] and not parallel:
            landmarks = find_landmarks(task)
            if landmarks.bound > bound:
                bound, source = landmarks.bound, f"{landmarks.bound} disjoint action landmarks"
        details["lower_bound"] = {"value": bound, "source": source}
        states = _state_bound(task)
        loopfree = options["loopfree"] == "on" or (options["loopfree"] == "auto" and len(task.atoms) <= 400)
        enc = Encoding(task, options["solver"], parallel, options["amo"], landmarks, loopfree)
        try:
            return self._loop(model, enc, options, deadline, start, details, bound, states, seconds,
                              lambda: _sat_plan(enc, model, parallel, details))
        finally:
            enc.close()

    # --- SMT ---------------------------------------------------------------------------------
    def _run_smt(self, model: Model, options: Mapping[str, Any], deadline: float | None, start: float,
                 details: dict[str, Any]) -> Result:
        from adlne.grounding.ground import check_classical
        check_classical(model)
        initial, open_vars = classical_initial(model)
        seconds = {"grounding": 0.0, "encoding": 0.0, "solving": 0.0}
        details.update(solver="z3 " + ".".join(map(str, _z3_version())), seconds=seconds)
        if open_vars:
            details["notes"] = [f"Init leaves {n} open: fixed to {initial[n]}" for n in open_vars]
        determinisation = "first" if options["determinisation"] == "first" else "all"
        loopfree = options["loopfree"] != "off"
        enc = SmtEncoding(model, initial, determinisation, loopfree)
        states = 1
        for v in enc.dynamic:
            states *= v.size
        details["lower_bound"] = {"value": 0, "source": "none (lifted)"}
        return self._loop(model, enc, options, deadline, start, details, 0, states, seconds,
                          lambda: _smt_plan(enc, model, initial, details))

    # --- the horizon loop --------------------------------------------------------------------
    def _loop(self, model: Model, enc: Any, options: Mapping[str, Any], deadline: float | None,
              start: float, details: dict[str, Any], bound: int, states: int,
              seconds: dict[str, float], extract: Any) -> Result:
        max_horizon = options["max_horizon"]
        refuted_by_solver = 0
        proof = None
        status = Status.UNKNOWN
        horizon = 0
        if bound > states - 1:
            details["horizon"] = 0
            details["proof"] = (f"every plan has at least {bound} steps, more than a loop-free path "
                                f"through at most {states} states can have")
            self._sizes(enc, details, seconds)
            return self._result(model, Status.NO_PLAN, start, details)
        for horizon in range(0, max_horizon + 1):
            while enc.horizon < horizon:
                if deadline is not None and time.perf_counter() > deadline:
                    return self._timeout(model, enc, start, details, seconds, horizon - 1)
                enc.extend()
            if horizon < bound:
                continue
            found = enc.solve([enc.goal_literal(horizon)], deadline)
            if found is None:
                return self._timeout(model, enc, start, details, seconds, horizon)
            if found:
                details["horizon"] = horizon
                details["refuted_horizons"] = {"by_solver": refuted_by_solver, "by_lower_bound": bound}
                self._sizes(enc, details, seconds)
                plan, cost = extract()
                return self._result(model, Status.PLAN, start, details, plan, cost)
            enc.refute(horizon)
            refuted_by_solver += 1
            if horizon >= states - 1:
                proof = (f"every horizon up to {horizon} is refuted and the task has at most "
                         f"{states} states, so no loop-free plan is longer")
                break
            if enc.lam is not None:
                path = enc.solve([enc.lam], deadline)
                if path is None:
                    return self._timeout(model, enc, start, details, seconds, horizon)
                if not path:
                    proof = (f"every horizon up to {horizon} is refuted and no loop-free path has "
                             f"{horizon} steps, so no longer plan exists")
                    break
        details["horizon"] = horizon
        self._sizes(enc, details, seconds)
        if proof is not None:
            details["proof"] = proof
            status = Status.NO_PLAN
        else:
            details["reason"] = f"no plan up to the horizon {horizon} (max_horizon); not proven unsolvable"
        return self._result(model, status, start, details)

    @staticmethod
    def _sizes(enc: Any, details: dict[str, Any], seconds: dict[str, float]) -> None:
        variables, clauses = enc.size()
        details["variables"] = variables
        details["clauses" if isinstance(enc, Encoding) else "assertions"] = clauses
        seconds["encoding"] = enc.seconds_encoding
        seconds["solving"] = enc.seconds_solving

    def _timeout(self, model: Model, enc: Any, start: float, details: dict[str, Any],
                 seconds: dict[str, float], horizon: int) -> Result:
        details["horizon"] = max(horizon, 0)
        details["reason"] = f"time limit reached at horizon {max(horizon, 0)}"
        self._sizes(enc, details, seconds)
        return self._result(model, Status.TIMEOUT, start, details)

    def _result(self, model: Model, status: Status, start: float, details: dict[str, Any],
                plan: tuple[str, ...] | None = None, cost: int | None = None) -> Result:
        return Result(status, self.name, plan=plan, length=len(plan) if plan is not None else None,
                      cost=cost, seconds=time.perf_counter() - start, details=details, file=model.file)


def _z3_version() -> tuple[int, ...]:
    import z3
    return z3.get_version()


def _state_bound(task: Any) -> int:
    """An upper bound on the number of states: the product of group sizes times 2^(other atoms)."""
    in_group = {a for g in task.groups for a in g}
    bits = len(task.atoms) - len(in_group)
    log2 = bits + sum(math.log2(len(g)) for g in task.groups if g)
    if log2 > 62:
        return 1 << 62
    total = 1 << bits
    for g in task.groups:
        total *= max(len(g), 1)
    return total


def _step_cost(model: Model, name: str, s: Mapping[str, int], s2: Mapping[str, int]) -> int:
    action = model.action[name.split("#")[0]]
    return eval_int(action.cost, s) + sum(p.weight for p in model.penalties if holds(p.formula, s2))


def _sat_plan(enc: Encoding, model: Model, parallel: bool, details: dict[str, Any]
              ) -> tuple[tuple[str, ...], int]:
    task = enc.task
    steps = enc.plan_steps()
    plan: list[str] = []
    atoms = task.initial
    state = atoms_to_state(task, atoms)
    cost = 0
    listed = []
    for t, ops in enumerate(steps):
        for j in ops:
            op = task.operators[j]
            atoms = apply(op, atoms)
            nxt = atoms_to_state(task, atoms)
            cost += _step_cost(model, op.action, state, nxt)
            state = nxt
            plan.append(op.action)
            listed.append([t, op.action])
    details["steps"] = listed
    if parallel:
        details["parallel_steps"] = [[task.operators[j].action for j in ops] for ops in steps]
        details["optimal"] = "fewest ∀-step parallel steps (the sequential length is not minimised)"
    else:
        details["optimal"] = "shortest plan (fewest actions)"
    details["operators_used"] = [task.operators[j].name for ops in steps for j in ops]
    return tuple(plan), cost


def _smt_plan(enc: SmtEncoding, model: Model, initial: Mapping[str, int], details: dict[str, Any]
              ) -> tuple[tuple[str, ...], int]:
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
    cost = sum(_step_cost(model, n, states[t], states[t + 1]) for t, n in enumerate(names))
    details["steps"] = [[t, n] for t, n in enumerate(names)]
    details["optimal"] = "shortest plan (fewest actions)"
    return tuple(names), cost

"""The ``goap`` backend: grounded A* (the GOAP planner of thesis sections 2.2.1 and 4.1.1).

The model is read classically (spec section 7) and grounded to a ``GroundTask`` by
``adlne.grounding``; the search runs on bit-set states (``bitset``). Two modes:

- ``mode=standard`` (default): A*, weighted A* or greedy best-first search with one of the
  heuristics of ``heuristics``; A* with an admissible heuristic (the default, LM-cut) returns a
  cheapest plan under ``COST`` and ``Penalty`` (thesis 4.2.2), and ``details`` says so.
- ``mode=task_planning``: the algorithm of NRG's ROS package that the thesis used (see
  ``task_planning`` for what it does and what differs).

``GOAPBackend.replan`` plans again from a given current state (the interrupts of thesis
sections 4.1.2 and 4.2.2). Models with an environment are planned on the determinisation
(first outcome, or ``determinisation=all``) with the environment frozen, and ``details`` says
that the plan has no guarantee.

    planners solve examples/vault.adl --backend goap
    planners solve examples/vault.adl --backend goap --opt mode=task_planning
    planners solve examples/vault.adl --backend goap --opt heuristic=hff --opt search=gbfs
    planners solve examples/vault.adl --backend goap --opt search=wastar --opt weight=3
"""

from __future__ import annotations

from types import MappingProxyType

import time
from dataclasses import replace
from typing import Any, Mapping

from adlne.errors import PlannersError
from adlne.expr import Const
from adlne.grounding.task import GroundTask
from adlne.limits import Deadline, LimitLike
from adlne.model import Model
from planners.base import Capabilities, Option, Result, Status, parse_bool, run_checked

from . import heuristics
from .bitset import BitTask, SuccessorGenerator, mask
from .fd_order import in_fd_order
from .replanning import GroundingCache
from .search import SEARCHES, SearchOutcome, best_first, kernel_best_first, kernel_unsupported, loop_cached
from .task_planning import task_planning_search

MODES = ("standard", "task_planning")
#: ``kernel=auto`` runs the search kernel from the start on a task of this many atoms or more when
#: its code is cached: numba's fixed cost (about 0.5 s CPU since round 9: importing numpy and numba
#: 0.35-0.38 s, loading the cached kernel 0.11-0.14 s, ``benchmarks.goap_fixed_cost``) then pays
#: (elevators/task01, 61 atoms: 2.35 s of search in Python against 0.14 in the kernel; every STRIPS
#: task below 50 atoms but gripper/task03-04 and logistics/task04 is solved in Python in under 0.4 s)
KERNEL_FROM_ATOMS = 50
#: CPU seconds of the Python loop after which ``kernel=auto`` hands over to the cached search
#: kernel: what numba's import and cache load cost in a fresh process since round 9 (0.46-0.52 s
#: CPU, ``benchmarks.goap_fixed_cost``), so a search costs at most about twice what the better of
#: the two loops would have (the ski-rental rule: no estimate made early in the search told the
#: tasks apart, see the README's round 9). The searches solved in Python (all STRIPS tasks below
#: 50 atoms but gripper/task03-05 and logistics/task04) take under 0.26 s CPU of search, but
#: gripper/task02 0.39 s, which handed over at round 8's 0.4 s under load (1.30 s CPU in all)
HANDOFF_AFTER = 0.5
#: ``ties`` option -> the mask of LM-cut tie orders the search kernel maximises over
#: (``kernels.lmcut_value``'s ``tie``: bit 0 last in, first out in the first exploration, bit 1
#: the later of equal preconditions in the update, bit 2 (``heuristics.PUBLISHED``) the published
#: precondition choice without goal zone and border detection; order 0, Fast Downward's, is
#: always computed). ``three``, the default, adds the published choice to ``two``: on ipc-costs
#: elevators p05 36,654 expansions against 87,047 with ``two`` (the published choice alone 87,304)
TIES = {"one": 0, "two": 1 << 3, "three": (1 << 3) | (1 << heuristics.PUBLISHED),
        "four": (1 << 1) | (1 << 2) | (1 << 3)}
#: the ``evaluation`` option's values (``search_kernel.run``: deferred evaluation)
EVALUATIONS = ("deferred", "eager")
STATIC_GUARANTEE = "none: the environment was assumed static"


def _weight(text: str) -> float:
    w = float(text)
    if not w >= 1:
        raise ValueError("the weight must be a number >= 1")
    return w


def _determinisation(text: str) -> str:
    return "all-outcomes" if text.strip() == "all" else text.strip()


def declares_costs(model: Model) -> bool:
    """True when some ``SYS`` action has a ``COST`` other than the default 1, or a ``Penalty`` exists."""
    return bool(model.penalties) or any(a.cost != Const(1) for a in model.actions if a.is_sys)


def _action_order(model: Model, task: GroundTask) -> GroundTask:
    """``task`` with its operators in the order of the model's actions (stable within one)."""
    rank = {a.name: i for i, a in enumerate(model.actions)}

    def key(i: int) -> tuple[int, int]:
        name = task.operators[i].action
        r = rank.get(name, rank.get(name.split("#", 1)[0], len(rank)))
        return (r, i)

    order = sorted(range(len(task.operators)), key=key)
    return replace(task, operators=tuple(task.operators[i] for i in order))


def _heuristic_kernel(bt: BitTask, options: Mapping[str, Any]) -> str:
    """How the Python loop evaluates h_max / LM-cut: ``python`` under ``kernel=auto`` when the
    search kernel can take the task over (the hand-over goes straight to it: loading the
    heuristic's own kernels first cost about 0.4 s CPU more, logistics/task04), else ``kernel``."""
    kernel = options["kernel"]
    used = heuristics.effective_name(options["heuristic"], bt)
    if kernel == "auto" and not kernel_unsupported(bt, used):
        return "python"
    return kernel


class GOAPBackend:
    """Grounded A* over Boolean world states; ``mode=task_planning`` repeats NRG's GOAP."""

    name = "goap"
    description = "grounded A* (GOAP) with LM-cut, h_max, h_FF, ...; task_planning compatibility mode"
    capabilities = Capabilities(environment=False, nondeterminism=False, integers=True, costs=True,
                                determinises=True)
    options: Mapping[str, Option] = MappingProxyType({
        "mode": Option("standard", str, "standard search, or task_planning (NRG's GOAP)", MODES),
        "search": Option("astar", str, "astar, gbfs (greedy best-first) or wastar (weighted A*)",
                         SEARCHES),
        "heuristic": Option("lmcut", str, "blind, goalcount, hmax, lmcut (admissible: blind, "
                            "hmax, lmcut), hadd or hff", heuristics.NAMES),
        "kernel": Option("auto", str, "how h_max, LM-cut and the search loop run: auto (Python until "
                         "the heuristic has spent 0.5 s, then the numba kernels, same values and "
                         "plans), numba or python",
                         heuristics.KERNELS),
        "ties": Option("three", str, "LM-cut's supporter ties in the search kernel: one (Fast "
                       "Downward's order, as the Python loop), two, three (two and the published "
                       "precondition choice) or four (the maximum over that many tie orders, "
                       "taken when a state is first popped: same costs, fewer expansions)",
                       tuple(TIES)),
        "evaluation": Option("deferred", str, "when the search kernel's A* evaluates LM-cut: "
                             "deferred (a state when first popped, opened with a bound from its "
                             "parent's cuts: same costs, far fewer evaluations) or eager (every "
                             "generated state, as Fast Downward and the Python loop)",
                             EVALUATIONS),
        "weight": Option(2.0, _weight, "the weight W of wastar (priority g + W*h)"),
        "determinisation": Option("first", _determinisation, "first (the first outcome of each "
                                  "action) or all-outcomes (one operator per outcome)",
                                  ("first", "all-outcomes")),
        "relevance": Option(True, parse_bool, "drop the operators and atoms no goal needs "
                            "(backward relevance analysis) before searching"),
    })  # frozen: shared by every instance, never mutated

    def __init__(self) -> None:
        self._groundings = GroundingCache()

    def _solve(self, model: Model, options: Mapping[str, Any], deadline: Deadline) -> Result:
        """Ground the classical reading of ``model`` and search it."""
        start = time.perf_counter()
        task = self._ground(model, options, None, deadline)
        return self._search(model, task, task.initial, {}, options, deadline, start)

    def replan(self, model: Model, state: Mapping[str, int], options: Mapping[str, Any] | None = None,
               deadline: LimitLike = None) -> Result:
        """A new plan from the current ``state`` (a value for every variable of ``model``).

        The grounding of an earlier call is reused when it covers ``state`` (see ``replanning``).
        """
        missing = [v.name for v in model.variables if v.name not in state]
        if missing:
            raise PlannersError(f"replan: the state gives no value to {', '.join(missing[:5])}"
                                + (" ..." if len(missing) > 5 else ""))

        limit = Deadline.of(deadline)

        def run(opts: dict[str, Any]) -> Result:
            start = time.perf_counter()
            task, initial, prepared, reused = self._groundings.task(
                model, state, opts["determinisation"], lambda: self._ground(model, opts, state, limit))
            result = self._search(model, task, initial, prepared, opts, limit, start)
            return replace(result, details={**result.details, "replanned_from": dict(state),
                                            "grounding_reused": reused})

        return run_checked(self, model, options, run)

    # -- internals -------------------------------------------------------------------------
    @staticmethod
    def _ground(model: Model, options: Mapping[str, Any], initial: Mapping[str, int] | None,
                deadline: Deadline) -> GroundTask:
        from adlne.grounding import ground

        return ground(model, determinisation=options["determinisation"], initial=initial,
                      deadline=deadline, relevance=options["relevance"])

    @staticmethod
    def _prepare(model: Model, task: GroundTask, options: Mapping[str, Any], prepared: dict,
                 deadline: Deadline | None = None):
        """The task in search order (Fast Downward's successor order, ``fd_order``, outside task
        planning), its ``BitTask``, successor generator and heuristic."""
        mode = options["mode"]
        key = (mode, options["heuristic"], options["kernel"])
        if key in prepared:
            return prepared[key]
        if mode == "task_planning":
            task = _action_order(model, task)
            bt = BitTask.of(task, None if declares_costs(model) else [0] * len(task.operators))
            h = None
        else:
            task = in_fd_order(task, model, deadline)
            bt = BitTask.of(task)
            h = heuristics.make(options["heuristic"], bt, _heuristic_kernel(bt, options))
        prepared[key] = (task, bt, SuccessorGenerator(bt), h)
        return prepared[key]

    def _search(self, model: Model, task: GroundTask, initial: frozenset[int], prepared: dict,
                options: Mapping[str, Any], limit: Deadline, start: float) -> Result:
        deadline = limit.at
        mode = options["mode"]
        details: dict[str, Any] = {"mode": mode, "atoms": len(task.atoms),
                                   "operators": len(task.operators),
                                   "determinisation": options["determinisation"]}
        task, bt, succ, h = self._prepare(model, task, options, prepared, limit)
        if isinstance(getattr(h, "value", None), heuristics.Compiled):
            h.value.deadline = limit    # no first compilation of the kernels past this search's limit
        s0 = mask(initial)
        if mode == "task_planning":
            outcome = task_planning_search(bt, deadline, s0, succ)
            details.update(search="task_planning", heuristic="goal mismatch count",
                           action_costs="model" if declares_costs(model)
                           else "0 (no COST or Penalty declared)", optimal=False)
        else:
            used = heuristics.effective_name(options["heuristic"], bt)
            outcome, details["loop"] = self._best_first(bt, h, succ, used, options, limit, s0, prepared)
            if used == "lmcut" and details["loop"].startswith("numba"):
                details["ties"] = options["ties"]   # the Python loop takes Fast Downward's order
                if options["search"] == "astar":
                    details["evaluation"] = options["evaluation"]   # the Python loop: eager
            optimal = options["search"] == "astar" and used in heuristics.ADMISSIBLE
            details.update(search=options["search"], heuristic=used, optimal=optimal)
            if used != options["heuristic"]:
                details["heuristic_note"] = (f"{options['heuristic']} is not admissible with conditional "
                                             f"effects; {used} was used")
            if options["search"] == "wastar":
                details["weight"] = options["weight"]
        return self._result(model, task, outcome, details, start)

    @staticmethod
    def _best_first(bt: BitTask, h, succ, used: str, options: Mapping[str, Any], limit: Deadline,
                    s0: int, prepared: dict) -> tuple[SearchOutcome, str]:
        """The search in the Python loop or the search kernel (``kernel``: ``numba`` from the
        start; ``auto``: the Python loop, with h_max / LM-cut in Python (``_heuristic_kernel``),
        for ``HANDOFF_AFTER`` CPU seconds, or ``FRESH_COMPILE`` when the search kernel is not
        compiled yet and the deadline leaves time for compiling; the kernel then searches again
        from the start; ``auto`` on a task of ``KERNEL_FROM_ATOMS`` atoms or more with the
        kernel's code cached: the kernel from the start); the outcome and which loop gave it."""
        kernel, search, weight = options["kernel"], options["search"], options["weight"]
        why = kernel_unsupported(bt, used) if kernel != "python" else "kernel=python"
        if why:
            return best_first(bt, h, search, weight, limit.at, s0, succ), f"python ({why})"
        if kernel == "auto" and bt.n_atoms >= KERNEL_FROM_ATOMS and loop_cached():
            kernel = "numba (auto: a task of 50 atoms or more)"
        if kernel == "auto":
            fresh = not loop_cached()
            budget = heuristics.FRESH_COMPILE if fresh else HANDOFF_AFTER
            t0 = time.process_time()

            def handoff() -> bool:
                if time.process_time() - t0 <= budget:
                    return False
                return not fresh or limit.remaining() > heuristics.FRESH_COMPILE

            outcome = best_first(bt, h, search, weight, limit.at, s0, succ, handoff)
            if outcome.status != "handoff":
                return outcome, "python"
        key = ("kernel_search", used, id(bt))
        if key not in prepared:
            from .search_kernel import KernelSearch

            rt = getattr(h, "rt", None)
            prepared[key] = KernelSearch(bt, used, succ, rt)
        ties = TIES[options["ties"]] if used == "lmcut" else 0
        deferred = used == "lmcut" and search == "astar" and options["evaluation"] == "deferred"
        outcome = kernel_best_first(prepared[key], search, weight, limit.at, s0, ties, deferred)
        if deferred:
            kept, opened, popped = prepared[key].defer_probe
            outcome = replace(outcome, stats=replace(outcome.stats, deferred={
                "kept": kept, "opened_unevaluated": opened, "popped": popped}))
        return outcome, (kernel if kernel.startswith("numba")
                         else "numba (after a Python start, searched again)")

    def _result(self, model: Model, task: GroundTask, outcome: SearchOutcome,
                details: dict[str, Any], start: float) -> Result:
        details.update(outcome.stats.as_dict())
        st = outcome.stats
        details["expansions_per_second"] = round(st.expansions / st.seconds, 1) if st.seconds > 0 else None
        if task.notes:
            details["notes"] = list(task.notes)
        if model.has_environment:
            details["guarantee"] = STATIC_GUARANTEE
            details["plans_on"] = {"first": "the first-outcome determinisation",
                                   "all-outcomes": "the all-outcomes determinisation"
                                   }[details["determinisation"]]
        seconds = time.perf_counter() - start
        if outcome.status == "plan":
            assert outcome.ops is not None
            ops = [task.operators[i] for i in outcome.ops]
            plan = tuple(op.action for op in ops)
            details["search_cost"] = outcome.cost
            return Result(Status.PLAN, self.name, plan=plan, length=len(plan),
                          cost=sum(op.cost for op in ops), seconds=seconds, details=details,
                          file=model.file, optimal="cost" if details.get("optimal") is True else None)
        if outcome.status == "timeout":
            details["reason"] = (f"timeout after {seconds:.3f} s and {st.expansions} expansions "
                                 f"({st.generated} states generated)")
            return Result(Status.TIMEOUT, self.name, seconds=seconds, details=details, file=model.file)
        details["reason"] = "every reachable state was explored: no plan reaches the Goal"
        return Result(Status.NO_PLAN, self.name, seconds=seconds, details=details, file=model.file)

"""The ``symbolic`` backend: bidirectional uniform-cost search on BDDs, cost-optimal plans.

The model is read classically (spec section 7) and grounded as for ``goap``; invariant
synthesis (``adlne.grounding.invariants``) makes the finite-domain variables
(``adlne.grounding.fdr``) that are encoded in binary on a ``planners.bdd.Manager`` of this
backend's own (``encoding``), and ``search`` finds a cheapest plan. The plan is replayed on
the grounded task before it is returned (a failed replay is a ``BackendError``).

    planners solve examples/vault.adl --backend symbolic
    planners solve gripper/task04.pddl --backend symbolic --opt direction=forward
"""

from __future__ import annotations

import time
from types import MappingProxyType
from typing import Any, Mapping

from adlne.errors import BackendError
from adlne.grounding import applicable, apply, finite_domain, ground
from adlne.grounding.ground import check_classical
from adlne.limits import Deadline
from adlne.model import Model
from planners.base import Capabilities, Option, Result, Status, parse_bool
from planners.bdd.manager import KINDS, Manager

from .encoding import SymbolicTask
from .search import DIRECTIONS, SymbolicSearch

STATIC_GUARANTEE = "none: the environment was assumed static"


class SymbolicBackend:
    """Cost-optimal classical planning by symbolic (BDD) bidirectional uniform-cost search."""

    name = "symbolic"
    description = "bidirectional uniform-cost search on BDDs over mutex-group variables (cost-optimal)"
    capabilities = Capabilities(environment=False, nondeterminism=False, integers=True, costs=True,
                                determinises=True)
    options: Mapping[str, Option] = MappingProxyType({
        "direction": Option("bidirectional", str, "bidirectional, forward or backward", DIRECTIONS),
        "bdd": Option("cudd", str, "the BDD package (dd.cudd, or dd.autoref in pure Python)", KINDS),
        "relevance": Option(True, parse_bool, "drop the operators and atoms no goal needs "
                            "(backward relevance analysis) before searching"),
    })  # frozen: shared by every instance, never mutated

    def _solve(self, model: Model, options: Mapping[str, Any], deadline: Deadline) -> Result:
        start = time.perf_counter()
        check_classical(model)
        task = ground(model, deadline=deadline, relevance=options["relevance"])
        fd = finite_domain(task, deadline=deadline)
        details: dict[str, Any] = {"atoms": len(task.atoms), "operators": len(task.operators),
                                   "variables": len(fd.variables), "direction": options["direction"],
                                   "bits": 0}
        if task.notes:
            details["notes"] = list(task.notes)
        if model.has_environment:
            details["guarantee"] = STATIC_GUARANTEE
        mgr = Manager(options["bdd"])
        st = SymbolicTask(fd, mgr)
        details["bits"] = len(st.all_bits)
        t0 = time.perf_counter()
        out = SymbolicSearch(st, options["direction"], deadline).run()
        details.update(out.stats, search_seconds=round(time.perf_counter() - t0, 6))
        seconds = time.perf_counter() - start
        if out.status == "no_plan":
            details["reason"] = "a direction of the search was exhausted without meeting the other"
            return Result(Status.NO_PLAN, self.name, seconds=seconds, details=details, file=model.file)
        assert out.ops is not None
        ops = [fd.operators[i] for i in out.ops]
        _replay(task, [op.name for op in ops], out.cost)
        plan = tuple(op.action for op in ops)
        details["optimal"] = True
        return Result(Status.PLAN, self.name, plan=plan, length=len(plan), cost=sum(op.cost for op in ops),
                      seconds=seconds, details=details, file=model.file, optimal="cost")


def _replay(task, names: list[str], cost: int | None) -> None:
    """Apply the plan's operators on the grounded task; a step that fails is our bug."""
    by_name = {op.name: op for op in task.operators}
    s = task.initial
    total = 0
    for k, name in enumerate(names):
        op = by_name[name]
        if not applicable(op, s):
            raise BackendError(f"symbolic: the plan's step {k + 1} ({name}) does not apply")
        s = apply(op, s)
        total += op.cost
    if not (task.goal_pos <= s and not task.goal_neg & s) or total != cost:
        raise BackendError(f"symbolic: the plan does not reach the goal at cost {cost}")

"""The calls of an incremental SAT solver under a deadline, timed.

A solver that can be interrupted (glucose, minisat, ...) is stopped by a timer at the deadline;
CaDiCaL in pysat cannot be, so it runs in slices of a conflict budget with the deadline checked
between them; CaDiCaL's stable mode may be asked for the first call (``SolverCalls.stable``).
"""

from __future__ import annotations

import threading
import time
from typing import Any


class SolverCalls:
    """``solve`` and ``solve_budget`` of one pysat solver (owned by its ``Encoding``), timed."""

    def __init__(self, solver: Any, name: str, stable: bool) -> None:
        self.solver = solver
        self.name = name
        self.stable = stable
        self.seconds = 0.0
        self._solved = False
        self._can_interrupt: bool | None = None

    def solve(self, assumptions: list[int], deadline: float | None) -> bool | None:
        """Satisfiable, unsatisfiable, or None when the deadline passed first.

        Under a deadline, a solver that can be interrupted (glucose, minisat, ...) runs with
        ``solve_limited(expect_interrupt=True)`` and a timer calls its ``interrupt()`` at the
        deadline, so a hard horizon is stopped inside the search; CaDiCaL in pysat has no
        interrupt, so it runs in slices of a conflict budget (``conf_budget``) sized to take
        about 0.05-0.3 s each, with the deadline checked between slices.
        """
        start = time.perf_counter()
        stable = self._stable_first(True)
        try:
            if deadline is None:
                return bool(self.solver.solve(assumptions=assumptions))
            if self._interruptible():
                return self._solve_interrupted(assumptions, deadline)
            return self._solve_in_slices(assumptions, deadline)
        finally:
            if stable:
                self._stable_first(False)
            self.seconds += time.perf_counter() - start

    def _stable_first(self, on: bool) -> bool:
        """CaDiCaL's stable mode only (``stabilizeonly``: no restarts) for the first call: the lower
        bound's horizon, where the vault's plan is (150 cabinets: 1.2 s of solving against 7.9 s);
        the refutations after it (gripper/task04) run twice as fast in the default mode."""
        if not self.stable or not self.name.startswith("cadical") or (on and self._solved):
            return False
        self._solved = True
        try:
            self.solver.configure({"stabilizeonly": int(on)})
        except (AttributeError, NotImplementedError):
            return False
        return True

    def solve_budget(self, assumptions: list[int], deadline: float | None, conflicts: int) -> bool | None:
        """As ``solve``, but None also when ``conflicts`` conflicts pass first (the caller tells the
        two apart by the deadline); solvers without a conflict budget run to the end."""
        start = time.perf_counter()
        try:
            spent, budget = 0, min(2000, conflicts)
            while spent < conflicts:
                if deadline is not None and deadline - time.perf_counter() <= 0:
                    return None
                try:
                    self.solver.conf_budget(budget)
                except NotImplementedError:
                    return self.solve(assumptions, deadline)
                result = self.solver.solve_limited(assumptions=assumptions)
                if result is not None:
                    return bool(result)
                spent += budget
                budget = min(2 * budget, conflicts - spent)
            return None
        finally:
            self.seconds += time.perf_counter() - start

    def _interruptible(self) -> bool:
        """Whether the solver has ``interrupt()`` (found out once)."""
        if self._can_interrupt is None:
            try:
                self.solver.clear_interrupt()
                self._can_interrupt = True
            except NotImplementedError:
                self._can_interrupt = False
        return self._can_interrupt

    def _solve_interrupted(self, assumptions: list[int], deadline: float) -> bool | None:
        left = deadline - time.perf_counter()
        if left <= 0:
            return None
        timer = threading.Timer(left, self.solver.interrupt)
        timer.daemon = True
        timer.start()
        try:
            result = self.solver.solve_limited(assumptions=assumptions, expect_interrupt=True)
        finally:
            timer.cancel()
            self.solver.clear_interrupt()
        return None if result is None else bool(result)

    def _solve_in_slices(self, assumptions: list[int], deadline: float) -> bool | None:
        budget = 2000
        while True:
            if deadline - time.perf_counter() <= 0:
                return None
            t0 = time.perf_counter()
            try:
                self.solver.conf_budget(budget)
            except NotImplementedError:
                return bool(self.solver.solve(assumptions=assumptions))
            result = self.solver.solve_limited(assumptions=assumptions)
            if result is not None:
                return bool(result)
            spent = time.perf_counter() - t0
            if spent < 0.05:
                budget *= 2
            elif spent > 0.3 and budget > 100:
                budget //= 2

"""The GR(1) game restricted to the states reachable from the initial states (issue 17, twelfth round).

``R`` is the least set that holds every initial state and is closed under both players' moves:

    R = mu S. (theta_e & theta_s & dom) | post(S),   post(S) = (exists V. S & rho_e & rho_s)[V' := V]

(``V`` the current bits; a symbolic breadth-first search on the frontier, ``reachable``).

Why the answer is unchanged. Let ``s`` be in ``R`` and ``T`` any set of transitions. Then

    cpre(T)(s) = forall x'. rho_e(s, x') -> exists y'. rho_s(s, x', y') & T(s, x', y')

reads ``T`` only at moves ``(x', y')`` with ``rho_e & rho_s``, and every such move leads into
``R`` (closure), so ``cpre(T & R') & R = cpre(T) & R``. Where the environment is stuck at ``s``
(no ``x'`` satisfies ``rho_e``) both sides hold at ``s`` whatever ``T``; where the system is stuck
after some allowed ``x'`` (no ``y'`` satisfies ``rho_s``) both fail. So the game on ``R`` alone,
with the same relations, is a game (no move leaves ``R``) whose plays from a state of ``R`` are
the full game's plays from it: its winning region is ``W & R``. ``solve_game`` solves it
exactly when the domain is ``dom & R``, since every ``Z``, ``Y`` and ``X`` it makes lies in the
domain and, inside ``R``, each ``cpre`` is the restricted game's (each of its heuristics is exact
on any game). The initial states lie in ``R``, so realizability, the winning initial states and
the moves from every winning state of ``R`` (the targets agree on ``R'``, where every move from
``R`` ends) are the same: the explicit strategy from the initial states is the same automaton.
What changes is the winning region reported (``Strategy.winning``): ``W & R``, not ``W``.

Measured (docs/performance/gr1.md, "Dynamic navigation under 1 s", twelfth round): where many
unreachable states take many ``Z`` rounds to fall out, the fixpoint runs far fewer rounds
(switching cases 4, 5, 6), but inside ``R`` the sets' diagrams are larger (dynamic navigation:
``W`` 3,529 nodes, ``W & R`` 6,794), and where ``R`` saves no rounds the fixpoint is slower
(dynamic navigation, switching cases 1-3 and 7-9, two_customer_waiter) or no faster (the grid):
hence an option, off by default (``--opt reachable=true``).
"""

from __future__ import annotations

import dataclasses
import logging
import time
from typing import Any

from adlne.limits import Deadline

log = logging.getLogger(__name__)


def reachable(game: Any, deadline: Deadline) -> tuple[Any, int]:
    """The states reachable from ``theta_e & theta_s`` under ``rho_e & rho_s``, and the search's steps."""
    mgr, enc = game.mgr, game.enc
    moves = game.rho_e & game.rho_s
    region = front = game.theta_e & game.theta_s & game.dom
    steps = 0
    while front != mgr.false:
        steps += 1
        deadline.progress("gr1 reachable states (steps)", steps, None)
        image = mgr.swap(mgr.and_exists(moves, front, enc.cur_bits), enc.prime_pairs)
        front = image & ~region
        region |= front
    return region, steps


def restricted(game: Any, deadline: Deadline) -> tuple[Any, dict[str, Any]]:
    """The game with its domain cut to the reachable states (module docstring), and what was found."""
    start = time.process_time()
    region, steps = reachable(game, deadline)
    info = {"steps": steps, "states": game.state_count(region), "domain_states": game.state_count(game.dom),
            "nodes": game.mgr.dag_size(region), "cpu_seconds": round(time.process_time() - start, 6)}
    log.debug("reachable states: %s", info)
    return dataclasses.replace(game, dom=game.dom & region, safe_pre=game.safe_pre & region), info

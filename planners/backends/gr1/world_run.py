"""One step of a forced run read off the world form's strategy steps (issue 17, the vault's plan).

``Strategy.forced_run`` steps a ``Controller``: per step it cuts the environment's relation at
the state twice (its moves, then the controller's check that the next inputs are allowed), the
strategy's moves of the breadth-first round that holds the state, the goal counter's update, and
builds a cube of every bit in Python each time (0.32-0.42 s of CPU for the vault's 203 steps
at N = 100, ``rho_e`` of 52,734 nodes). With the world form's search (``world.WorldStrategy``),
``Strategy.steps`` (made once, before the plan in ``backend._extract``) holds the strategy's
transitions from every state it reaches,
``reached & adv[j][k] & rho_e & moves[j]``. A run of the strategy from a reached state stays in
reached states, so its next state is the one valuation of the next bits in the cut of
``steps[j][k]`` at the state, and the goal counter moves to the first ``k`` whose cut is not
empty (the ``Controller``'s first ``k`` whose ``adv[j][k]`` holds: the transition is in
``steps[j][k]`` exactly when ``adv[j][k]`` holds on it). One cut of the steps per step (a path
per reached state: 43,464 nodes at N = 100; 0.08 s for the 203 cuts and picks alone).

Where the cut does not decide a single next state (no transition: the environment has no move,
or the state was not reached; several: the environment has several moves), ``None`` leaves the
step to the ``Controller``, which gives the same answer and the same reasons as before.
"""

from __future__ import annotations

from typing import Any

from .world import WorldStrategy


def step_by_steps(strategy: Any, ctl: Any) -> dict[str, int] | None:
    """The next state (input and output values) of ``ctl``'s run, the controller moved there; None: undecided."""
    g = strategy.game
    mgr, enc = g.mgr, g.enc
    nbits = enc.next_bits
    for k, rel in enumerate(strategy.steps[ctl.goal]):
        if rel == mgr.false:
            continue
        cut = mgr.cofactor(rel, ctl.assignment)
        if cut == mgr.false:
            continue
        if mgr.count(cut, len(nbits)) != 1:
            return None
        nxt = mgr.pick_one(cut, nbits)
        assert nxt is not None, "a cut with one valuation has it"
        ctl.assignment = {enc.unprime_names[b]: v for b, v in nxt.items()}
        ctl.goal = k
        x = enc.decode(ctl.assignment, enc.inputs)
        ctl.values = dict(x, **enc.decode(ctl.assignment, enc.outputs))
        return dict(ctl.values)
    return None


def applies(strategy: Any) -> bool:
    """The strategy is the world form's (its steps, made on first use, hold only the states it reaches)."""
    return isinstance(getattr(strategy.fixpoint, "moves", None), WorldStrategy)

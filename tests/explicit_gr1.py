"""An explicit-state GR(1) game solver on ``adlne.gr1spec.GR1Spec``, for tests (small specs only).

The fixpoint is the one of Piterman, Pnueli and Sa'ar, "Synthesis of Reactive(1) Designs"
(VMCAI 2006; Bloem et al., JCSS 78(3), 2012), with liveness formulas read on transitions as
Slugs reads them (Ehlers and Raman, "Slugs: Extensible GR(1) Synthesis", CAV 2016).

Exact semantics:

- A *state* is a full valuation of the inputs then the outputs, in spec order, each variable
  within its domain ``lo..hi``. Every valuation is a state (none is excluded up front).
- *Turn model* (Mealy, as Slugs): from state ``v`` the environment picks next inputs ``x'``
  with ``env_trans(v, x')`` true (``env_trans`` may read current inputs and outputs and next
  inputs; reading a next output is an error), then the system, having seen ``x'``, picks next
  outputs ``y'`` with ``sys_trans(v, x', y')`` true. The new state is ``(x', y')``.
- ``CPre(T)(v)`` holds when for every ``x'`` allowed by ``env_trans`` there is a ``y'``
  allowed by ``sys_trans`` with ``T(v, (x', y'))``. Where no ``x'`` is allowed the environment
  is stuck and ``CPre`` holds (the system wins); where some ``x'`` leaves no ``y'``, it fails.
- Liveness formulas ``G_j`` (sys) and ``A_i`` (env) are evaluated on the transition
  ``(v, v')``; a formula without primes therefore speaks of ``v``. No sys liveness means one
  goal ``TRUE``; no env liveness means one assumption ``TRUE``.
- Winning region:
  ``Z = nu Z. AND_j mu Y. OR_i nu X. CPre((G_j & Z') | Y' | (!A_i & X'))``.
- *Realizable* when for every input valuation ``x`` with ``env_init(x)`` (``env_init`` may
  read inputs only) there is an output valuation ``y`` with ``sys_init(x, y)`` and ``(x, y)``
  in ``Z``.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import product
from typing import Sequence

from adlne.expr import Formula, conj, holds
from adlne.gr1spec import GR1Spec, Part

Valuation = tuple[int, ...]


@dataclass(frozen=True)
class ExplicitResult:
    """Realizability and the winning region (full valuations, inputs then outputs in spec order)."""

    realizable: bool
    winning_region: frozenset[Valuation]
    states: int


def _formula(parts: Sequence[Part]) -> Formula:
    return conj(*(p.formula for p in parts))


def _eval(f: Formula, cur: dict[str, int], nxt: dict[str, int] | None, part: str) -> bool:
    try:
        return holds(f, cur, nxt)
    except KeyError as exc:
        raise ValueError(f"{part} reads {exc.args[0]!r}, which is not available there") from None


def solve_gr1(spec: GR1Spec) -> ExplicitResult:
    """Solve a (small) GR(1) game by explicit enumeration of every valuation."""
    ins = [v.name for v in spec.inputs]
    outs = [v.name for v in spec.outputs]
    names = ins + outs
    in_vals = list(product(*(range(v.lo, v.hi + 1) for v in spec.inputs)))
    out_vals = list(product(*(range(v.lo, v.hi + 1) for v in spec.outputs)))
    states = [x + y for x in in_vals for y in out_vals]
    index = {s: i for i, s in enumerate(states)}
    env_trans, sys_trans = _formula(spec.env_trans), _formula(spec.sys_trans)
    goals = [p.formula for p in spec.sys_liveness] or [conj()]
    assumptions = [p.formula for p in spec.env_liveness] or [conj()]

    # moves[v] = one tuple per environment move x', of the successor indices the system may pick
    moves: list[list[tuple[int, ...]]] = []
    goal_ok: list[set[tuple[int, int]]] = [set() for _ in goals]
    assume_ok: list[set[tuple[int, int]]] = [set() for _ in assumptions]
    for v in states:
        cur = dict(zip(names, v))
        per_v: list[tuple[int, ...]] = []
        for x2 in in_vals:
            if not _eval(env_trans, cur, dict(zip(ins, x2)), "env_trans"):
                continue
            opts = []
            for y2 in out_vals:
                nxt = dict(zip(names, x2 + y2))
                if _eval(sys_trans, cur, nxt, "sys_trans"):
                    w = index[x2 + y2]
                    opts.append(w)
                    vi = index[v]
                    for j, g in enumerate(goals):
                        if _eval(g, cur, nxt, "sys_liveness"):
                            goal_ok[j].add((vi, w))
                    for i, a in enumerate(assumptions):
                        if _eval(a, cur, nxt, "env_liveness"):
                            assume_ok[i].add((vi, w))
            per_v.append(tuple(opts))
        moves.append(per_v)

    n = len(states)

    def cpre(target) -> set[int]:
        return {v for v in range(n) if all(any(target(v, w) for w in opts) for opts in moves[v])}

    z: set[int] = set(range(n))
    while True:
        z_new = set(range(n))
        for j in range(len(goals)):
            y: set[int] = set()
            while True:
                y_new: set[int] = set()
                for i in range(len(assumptions)):
                    x: set[int] = set(range(n))
                    while True:
                        x_new = cpre(lambda v, w: ((v, w) in goal_ok[j] and w in z) or w in y
                                     or ((v, w) not in assume_ok[i] and w in x))
                        if x_new == x:
                            break
                        x = x_new
                    y_new |= x
                if y_new == y:
                    break
                y = y_new
            z_new &= y
        if z_new == z:
            break
        z = z_new

    env_init, sys_init = _formula(spec.env_init), _formula(spec.sys_init)
    realizable = True
    for x0 in in_vals:
        if not _eval(env_init, dict(zip(ins, x0)), None, "env_init"):
            continue
        if not any(index[x0 + y0] in z and _eval(sys_init, dict(zip(names, x0 + y0)), None, "sys_init")
                   for y0 in out_vals):
            realizable = False
            break
    return ExplicitResult(realizable, frozenset(states[i] for i in z), n)

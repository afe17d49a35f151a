"""GR(1) game families for the ``gr1`` benchmarks, built directly as ``GR1Spec``s.

The grid game: a robot on an ``n`` x ``n`` grid moves north, east, south, west or stays (the
system's outputs ``rx``, ``ry``); one obstacle (the environment's input ``oy``) moves up and
down the middle column ``ox = n // 2`` by at most one row per step; the robot is never in the
obstacle's cell, now or next (as the T grid of thesis 2.5.3: ``!(r' = o')`` and ``!(r' = o)``).
The environment is fair, ``[]<>(oy = 0)``, and the robot must visit the two opposite corners
``(0, 0)`` and ``(n-1, n-1)`` infinitely often. The robot starts at ``(0, 0)``, the obstacle at
the top row. (The obstacle may move onto the robot, which must then step aside; an assumption
"the obstacle never enters the robot's cell" would let the robot park in the column at row 0
and win by making the fairness impossible.)
"""

from __future__ import annotations

from adlne.expr import And, Arith, Cmp, Const, Formula, Not, Var, conj, disj
from adlne.gr1spec import GR1Spec, GR1Variable, Part


def _eq(a: Var, b: Var | int) -> Formula:
    return Cmp("=", a, b if isinstance(b, Var) else Const(b))


def grid_game(n: int, fair: bool = True) -> GR1Spec:
    """The ``n`` x ``n`` grid game with one moving obstacle in the middle column."""
    assert n >= 3
    top, ox = n - 1, n // 2
    rx, ry, oy = Var("rx"), Var("ry"), Var("oy")
    rx2, ry2, oy2 = Var("rx", True), Var("ry", True), Var("oy", True)
    inputs = (GR1Variable("oy", 0, top, False),)
    outputs = (GR1Variable("rx", 0, top, False), GR1Variable("ry", 0, top, False))
    def plus(v: Var, k: int) -> Formula:
        return Arith("+", v, Const(k)) if k > 0 else Arith("-", v, Const(-k))

    moves = disj(
        conj(_eq(rx2, rx), _eq(ry2, ry)),                       # stay
        conj(Cmp("=", rx2, rx), Cmp("=", ry2, plus(ry, 1))),    # north
        conj(Cmp("=", rx2, plus(rx, 1)), Cmp("=", ry2, ry)),    # east
        conj(Cmp("=", rx2, rx), Cmp("=", ry2, plus(ry, -1))),   # south
        conj(Cmp("=", rx2, plus(rx, -1)), Cmp("=", ry2, ry)),   # west
    )
    obstacle = disj(Cmp("=", oy2, oy), Cmp("=", oy2, plus(oy, 1)), Cmp("=", oy2, plus(oy, -1)))
    avoid_next = Not(And((_eq(rx2, ox), Cmp("=", ry2, oy2))))
    avoid_now = Not(And((_eq(rx2, ox), Cmp("=", ry2, oy))))
    return GR1Spec(
        inputs=inputs, outputs=outputs,
        env_init=(Part(_eq(oy, top), "obstacle starts at the top"),),
        sys_init=(Part(conj(_eq(rx, 0), _eq(ry, 0)), "robot starts at (0, 0)"),),
        env_trans=(Part(obstacle, "obstacle moves by at most one row"),),
        sys_trans=(Part(moves, "robot moves N/E/S/W or stays"),
                   Part(avoid_next, "robot avoids the obstacle's next cell"),
                   Part(avoid_now, "robot avoids the obstacle's current cell")),
        env_liveness=(Part(_eq(oy, 0), "obstacle visits row 0"),) if fair else (),
        sys_liveness=(Part(conj(_eq(rx, 0), _eq(ry, 0)), "corner (0, 0)"),
                      Part(conj(_eq(rx, top), _eq(ry, top)), f"corner ({top}, {top})")),
        name=f"grid game {n}x{n}",
    )


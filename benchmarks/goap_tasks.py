"""Benchmark tasks for the ``goap`` backend: hand-made ``GroundTask``s and loaders of the others.

``vault`` and ``static_grid`` are used when the ADLnE loader or grounder is not importable
(else ``from_model`` grounds the example files); ``random_task`` gives seeded random STRIPS
tasks with negative preconditions; ``from_pyperplan`` turns a pyperplan task (its PDDL parser
and grounder on the IPC files) into a ``GroundTask``; ``to_json``/``from_json`` carry a task to
the pyperplan worker process.
"""

from __future__ import annotations

import random
from typing import Any, Iterable

from adlne.grounding.task import GroundOperator, GroundTask


def _op(name: str, pre_pos: Iterable[int], pre_neg: Iterable[int], add: Iterable[int],
        delete: Iterable[int], cost: int = 1) -> GroundOperator:
    return GroundOperator(name, name, frozenset(pre_pos), frozenset(pre_neg), frozenset(add),
                          frozenset(delete), cost)


def vault(n: int = 5) -> GroundTask:
    """The vault of thesis 4.1 with ``n`` cabinets, actions in the order of examples/vault.adl."""
    atoms = (["docked", "battery_low", "at_dockingArea"] + [f"at_cabinet[{i}]" for i in range(1, n + 1)]
             + [f"surveyed[{i}]" for i in range(1, n + 1)])
    ix = {a: i for i, a in enumerate(atoms)}
    cab = [ix[f"at_cabinet[{i}]"] for i in range(1, n + 1)]
    sv = [ix[f"surveyed[{i}]"] for i in range(1, n + 1)]
    d, b, area = ix["docked"], ix["battery_low"], ix["at_dockingArea"]
    ops = [_op(f"moveTo[{x + 1}]", [], [d, cab[x], b], [cab[x]], [area] + [c for c in cab if c != cab[x]])
           for x in range(n)]
    ops.append(_op("moveToDockingArea", [], [area], [area], cab))
    ops += [_op(f"survey[{x + 1}]", [cab[x]], [sv[x], b], [sv[x]], []) for x in range(n)]
    ops += [_op("unDock", [d], [b], [], [d]), _op("dock", [area], [d], [d], []),
            _op("chargeBattery", [d, b], [], [], [b])]
    return GroundTask(tuple(atoms), tuple(ops), frozenset({d, area}), frozenset([d] + sv), name=f"vault{n}")


# The grid of thesis figure 4.6 as far as the text gives it: a_x in 1..8 and a_y in 1..11 inside
# the border, start (4, 11), tasks at the four cells of the Slugs listing, a few walls, and the
# moving obstacles frozen in their lanes (y = 8: x 1..3, y = 6: x 3..5, y = 4: x 5..7).
GRID_W, GRID_H = 8, 11
GRID_START = (4, 11)
GRID_TASKS = ((2, 1), (3, 3), (6, 5), (7, 9))
GRID_WALLS = frozenset({(1, 2), (2, 2), (4, 2), (5, 2), (4, 7), (5, 7), (6, 7), (2, 10), (3, 10)})
GRID_LANES = {8: (1, 3), 6: (3, 5), 4: (5, 7)}
GRID_OBSTACLES = ((2, 8), (4, 6), (6, 4))


def static_grid(penalties: bool = False) -> GroundTask:
    """The static navigation grid: walls and frozen obstacles forbidden, or (with ``penalties``)
    allowed at cost 100 (walls) and 30 (every cell of an obstacle's lane), as in thesis 4.2.2."""
    lanes = {(x, y) for y, (lo, hi) in GRID_LANES.items() for x in range(lo, hi + 1)}
    cells = [(x, y) for x in range(1, GRID_W + 1) for y in range(1, GRID_H + 1)]
    atoms = [f"at[{x}][{y}]" for x, y in cells] + [f"task{k + 1}Done" for k in range(len(GRID_TASKS))]
    ix = {a: i for i, a in enumerate(atoms)}
    blocked = set(GRID_WALLS) | set(GRID_OBSTACLES)
    ops = []
    for x, y in cells:
        if not penalties and (x, y) in blocked:
            continue
        for name, dx, dy in (("North", 0, -1), ("East", 1, 0), ("South", 0, 1), ("West", -1, 0)):
            to = (x + dx, y + dy)
            if not (1 <= to[0] <= GRID_W and 1 <= to[1] <= GRID_H):
                continue
            cost = 1
            if to in blocked:
                if not penalties:
                    continue
                cost += 100 if to in GRID_WALLS else 0
            if penalties and to in lanes:
                cost += 30
            ops.append(_op(f"move{name}From[{x}][{y}]", [ix[f"at[{x}][{y}]"]], [],
                           [ix[f"at[{to[0]}][{to[1]}]"]], [ix[f"at[{x}][{y}]"]], cost))
    for k, (x, y) in enumerate(GRID_TASKS):
        done = ix[f"task{k + 1}Done"]
        ops.append(_op(f"doTask{k + 1}", [ix[f"at[{x}][{y}]"]], [done], [done], []))
    goal = frozenset(ix[f"task{k + 1}Done"] for k in range(len(GRID_TASKS)))
    start = frozenset({ix[f"at[{GRID_START[0]}][{GRID_START[1]}]"]})
    return GroundTask(tuple(atoms), tuple(ops), start, goal,
                      name="grid-penalties" if penalties else "grid")


def random_task(seed: int, n_atoms: int = 16, n_ops: int = 48, n_goals: int = 4,
                costs: tuple[int, ...] = (1,)) -> GroundTask:
    """A seeded random STRIPS task with negative preconditions (often solvable, not always)."""
    r = random.Random(seed)
    ops = []
    for k in range(n_ops):
        pre = r.sample(range(n_atoms), r.randint(1, 3))
        neg = set(pre[1:]) if r.random() < 0.3 else set()
        pos = set(pre) - neg
        eff = r.sample(range(n_atoms), r.randint(1, 3))
        add = set(eff[: max(1, len(eff) - 1)])
        delete = (set(eff) - add) | ({next(iter(pos))} if pos and r.random() < 0.5 else set())
        delete -= add
        ops.append(_op(f"o{k}", pos, neg, add, delete, r.choice(costs)))
    init = frozenset(a for a in range(n_atoms) if r.random() < 0.3)
    goal = frozenset(r.sample(range(n_atoms), n_goals))
    return GroundTask(tuple(f"p{i}" for i in range(n_atoms)), tuple(ops), init, goal, name=f"random{seed}")


def from_pyperplan(task: Any, name: str = "") -> GroundTask:
    """A pyperplan STRIPS task as a unit-cost ``GroundTask`` (operators in pyperplan's order)."""
    atoms = sorted(task.facts)
    ix = {a: i for i, a in enumerate(atoms)}
    ops = tuple(_op(o.name, (ix[f] for f in o.preconditions), (), (ix[f] for f in o.add_effects),
                    (ix[f] for f in o.del_effects - o.add_effects)) for o in task.operators)
    return GroundTask(tuple(atoms), ops, frozenset(ix[f] for f in task.initial_state),
                      frozenset(ix[f] for f in task.goals), name=name or task.name)


def to_json(task: GroundTask) -> dict[str, Any]:
    """A plain JSON object for ``task``."""
    return {"name": task.name, "atoms": list(task.atoms), "initial": sorted(task.initial),
            "goal_pos": sorted(task.goal_pos), "goal_neg": sorted(task.goal_neg),
            "operators": [[o.name, sorted(o.pre_pos), sorted(o.pre_neg), sorted(o.add),
                           sorted(o.delete), o.cost] for o in task.operators]}


def from_json(data: dict[str, Any]) -> GroundTask:
    """The ``GroundTask`` of ``to_json``."""
    ops = tuple(_op(n, p, q, a, d, c) for n, p, q, a, d, c in data["operators"])
    return GroundTask(tuple(data["atoms"]), ops, frozenset(data["initial"]), frozenset(data["goal_pos"]),
                      frozenset(data["goal_neg"]), name=data["name"])

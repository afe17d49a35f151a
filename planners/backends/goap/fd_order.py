"""Fast Downward's successor order: the operators of a ``GroundTask`` in the order its search generates them.

Fast Downward's successor generator (``search/task_utils/successor_generator_factory.cc``)
sorts the operators by their preconditions, each a list of ``(variable, value)`` pairs sorted
by variable, lexicographically (a stable sort: ties by operator number), and builds a tree
whose fork nodes visit contiguous ranges of that sequence in order and whose switch nodes pick
one sub-range by the state's value. So the operators applicable in a state come out in the
order of that sorted sequence: one fixed total order of the operators. Numbering our operators
in that order makes "operator order" (what ``bitset.SuccessorGenerator`` and the search kernel
return) Fast Downward's order, at no cost per expansion; with A*'s open list ordered by
``[g + h, h]`` with FIFO ties (``tiebreaking([sum([g(), h]), h])``, as ``search.OpenEntry``)
the expansions are then Fast Downward's.

The order depends on the translator's numbering (``translate/``, Helmert 2009, AIJ 173):

- operators are numbered by name (``sas_tasks.SASTask`` sorts them by ``(name, prevail,
  pre_post)``), e.g. ``stack b a``;
- variables come from the chosen mutex groups (the translator's greedy cover, ``choose_groups``
  here: ``adlne.grounding.fdr.choose_groups``, which our finite-domain tasks use, puts
  exactly-one groups first and takes the first of equals, so its variables differ), each group's atoms sorted by ``(predicate, arguments)`` and the groups sorted as lists
  (``fact_groups.sort_groups``); a value is the atom's place in its sorted group, "none of
  those" (on a one-atom variable: the atom false) last;
- the variables are then ordered by the causal graph (``variable_order.py``; Helmert 2006,
  JAIR 26, section 5.2): its strongly connected components in topological order (Tarjan 1972,
  successors visited by number), each component broken into a DAG greedily by the least
  incoming weight (an edge ``u -> v`` weighs the operators with a precondition on ``u`` and an
  effect on ``v``; edges into a goal variable weigh 100000 more and keep it last), and only the
  variables a goal variable depends on are kept.

Atoms are keyed by their source name (``Variable.source_name``, PDDL's ``(on b a)``), else by
the model's variable name and value; ``in_fd_order`` reorders only tasks read from PDDL. Operators whose preconditions break a mutex group never
apply (the translator drops them); with those that touch no kept variable they go last.
"""

from __future__ import annotations

import heapq
from collections import defaultdict, deque
from dataclasses import replace
from typing import Mapping, Sequence

from adlne.graphs import components
from adlne.grounding.invariants import mutex_groups
from adlne.grounding.task import GroundTask
from adlne.limits import Deadline
from adlne.model import Model

AtomKey = tuple[str, tuple[str, ...], int]
#: the extra weight of an edge into a goal variable (``variable_order.CausalGraph``)
GOAL_WEIGHT = 100000


def source_key(name: str) -> tuple[str, tuple[str, ...]]:
    """``(predicate, arguments)`` of ``(pred a b)``."""
    head, *args = name.strip("()").split()
    return head, tuple(args)


def atom_keys(task: GroundTask, sources: Mapping[str, str]) -> list[AtomKey]:
    """Each atom's sort key: ``(predicate, arguments, 1)`` from its source name (``sources``:
    model variable -> source name), else ``(variable, (), value)``."""
    keys: list[AtomKey] = []
    for a, name in enumerate(task.atoms):
        var, value = task.meaning[a] if task.meaning else (name, 1)
        src = sources.get(var, "")
        keys.append((*source_key(src), value) if src and value == 1 else (var, (), value))
    return keys


def in_fd_order(task: GroundTask, model: Model, deadline: Deadline | None = None) -> GroundTask:
    """``task`` with its operators numbered in Fast Downward's successor order (same operators),
    for a model read from PDDL (its actions have source names); any other model's task as it is
    (Fast Downward's order means nothing there, and the invariant synthesis costs: 0.4 s on
    examples/dynamic_navigation.adl's 10,954 operators)."""
    if not any(a.source_name for a in model.actions):
        return task
    order = fd_operator_order(task, {v.name: v.source_name for v in model.variables},
                              {a.name: a.source_name for a in model.actions}, deadline)
    if list(order) == list(range(len(task.operators))):
        return task
    return replace(task, operators=tuple(task.operators[j] for j in order))


def fd_operator_order(task: GroundTask, atom_sources: Mapping[str, str], action_sources: Mapping[str, str],
                      deadline: Deadline | None = None) -> list[int]:
    """The operator indices of ``task`` in Fast Downward's successor order (see the module)."""
    keys = atom_keys(task, atom_sources)
    groups = mutex_groups(task, deadline)
    variables = sort_groups(choose_groups(sort_groups(groups, keys), len(task.atoms)), keys)
    fact_of: dict[int, tuple[int, int]] = {}
    for v, atoms in enumerate(variables):
        for value, a in enumerate(atoms):
            fact_of[a] = (v, value)
    group_of: dict[int, list[int]] = defaultdict(list)
    for k, g in enumerate(groups):
        for a in g:
            group_of[a].append(k)
    conditions: list[dict[int, int] | None] = []
    graph_ops: list[tuple[list[int], list[int]]] = []
    for op in task.operators:
        cond = precondition(op.pre_pos, op.pre_neg, fact_of, group_of, variables)
        conditions.append(cond)
        if cond is not None:
            graph_ops.append((list(cond), effect_variables(op.add, op.delete, cond, fact_of, variables)))
            for e in op.effects:    # a conditional effect's condition is a source of its targets too
                graph_ops.append((list(cond) + [fact_of[a][0] for a in sorted(e.cond_pos)],
                                  effect_variables(e.add, e.delete, cond, fact_of, variables)))
    goal_vars = frozenset(fact_of[a][0] for a in task.goal_pos | task.goal_neg)
    rank = {v: r for r, v in enumerate(causal_graph_order(len(variables), graph_ops, goal_vars))}

    def sort_key(j: int):
        cond, op = conditions[j], task.operators[j]
        name = action_sources.get(op.action) or op.action     # "(stack b a)", as the translator's
        if cond is None:
            return (1, (), name, j)
        return (0, sorted((rank[v], value) for v, value in cond.items() if v in rank), name, j)

    return sorted(range(len(task.operators)), key=sort_key)


def sort_groups(groups, keys: Sequence[AtomKey]) -> list[list[int]]:
    """Each group's atoms by key, the groups as lists (``fact_groups.sort_groups``)."""
    return sorted((sorted(g, key=keys.__getitem__) for g in groups), key=lambda g: [keys[a] for a in g])


def choose_groups(groups: Sequence[Sequence[int]], n_atoms: int) -> list[list[int]]:
    """The translator's greedy cover (``fact_groups.choose_groups``, partial encoding): while a
    group covers two or more uncovered atoms, the largest, of equals the last in ``groups`` order
    (or the last to shrink to that size), without the atoms earlier choices took; then each
    atom left over alone."""
    live = [set(g) for g in groups]
    by_size: list[list[set[int]]] = [[] for _ in range(max(map(len, live), default=0) + 1)]
    of_atom: dict[int, list[set[int]]] = defaultdict(list)
    for g in live:
        by_size[len(g)].append(g)
        for a in g:
            of_atom[a].append(g)
    size = len(by_size) - 1
    uncovered = set(range(n_atoms))
    chosen: list[list[int]] = []
    while size > 1:
        bucket = by_size[size]
        if not bucket:
            size -= 1
            continue
        top = bucket.pop()
        if len(top) != size:
            by_size[len(top)].append(top)
            continue
        group = sorted(top)
        for a in group:
            for g in of_atom[a]:
                g.discard(a)
        uncovered.difference_update(group)
        chosen.append(group)
    return chosen + [[a] for a in sorted(uncovered)]


def precondition(pre_pos, pre_neg, fact_of, group_of, variables) -> dict[int, int] | None:
    """The precondition as ``variable -> value``, or None when two of its atoms are mutex (the
    operator never applies); a negative precondition is a fact only on a one-atom variable."""
    cond: dict[int, int] = {}
    seen: set[int] = set()
    for a in pre_pos:
        for k in group_of.get(a, ()):
            if k in seen:
                return None
            seen.add(k)
        v, value = fact_of[a]
        cond[v] = value
    for a in pre_neg:
        v, value = fact_of[a]
        if len(variables[v]) == 1:
            if cond.get(v) == 0:
                return None
            cond[v] = 1
    return cond


def effect_variables(add, delete, cond, fact_of, variables) -> list[int]:
    """The variables an operator changes: an add unless the precondition already has that
    value; a delete (to "none") unless an add sets the variable or the precondition says the
    deleted atom is false."""
    changed: dict[int, None] = {}
    added = set()
    for a in sorted(add):
        v, value = fact_of[a]
        added.add(v)
        if cond.get(v) != value:
            changed[v] = None
    for a in sorted(delete):
        v, value = fact_of[a]
        if v in added or cond.get(v, value) != value:
            continue
        changed[v] = None
    return list(changed)


def causal_graph_order(n_vars: int, ops: Sequence[tuple[list[int], list[int]]],
                       goal_vars: frozenset[int]) -> list[int]:
    """The kept variables in Fast Downward's causal-graph order; ``ops`` are ``(precondition
    variables, effect variables)``."""
    weight: dict[int, dict[int, int]] = defaultdict(lambda: defaultdict(int))
    preds: dict[int, set[int]] = defaultdict(set)
    for sources, targets in ops:
        for t in targets:
            for s in sources:
                if s != t:
                    weight[s][t] += 1
                    preds[t].add(s)
    order: list[int] = []
    for scc in strongly_connected(n_vars, [sorted(weight[v]) if v in weight else [] for v in range(n_vars)]):
        if len(scc) == 1:
            order.append(scc[0])
            continue
        inside = set(scc)
        edges: dict[int, list[tuple[int, int]]] = {}
        for v in scc:
            edges[v] = []
            for t, w in sorted(weight[v].items()):
                if t in inside:
                    if t in goal_vars:
                        edges[v].append((t, GOAL_WEIGHT + w))
                    edges[v].append((t, w))
        order += max_dag(edges, scc)
    needed = set(goal_vars)
    stack = list(goal_vars)
    while stack:
        for p in preds[stack.pop()]:
            if p not in needed:
                needed.add(p)
                stack.append(p)
    return [v for v in order if v in needed]


def strongly_connected(n: int, graph: Sequence[Sequence[int]]) -> list[list[int]]:
    """Tarjan's components of ``graph`` (nodes ``0..n-1``, ``adlne.graphs.components``), in
    topological order, each as its nodes were pushed on Tarjan's stack (the input order of
    ``max_dag``), as the translator's ``graph.py`` gives them."""
    return components(range(n), graph)[::-1]


def max_dag(edges: Mapping[int, Sequence[tuple[int, int]]], input_order: Sequence[int]) -> list[int]:
    """A component's variables, greedily the one of least incoming weight first (ties: the
    earliest in ``input_order``, then the earliest to reach that weight), removing its edges."""
    incoming: dict[int, int] = defaultdict(int)
    for out_edges in edges.values():
        for t, w in out_edges:
            incoming[t] += w
    by_weight: dict[int, deque[int]] = defaultdict(deque)
    for v in input_order:
        by_weight[incoming[v]].append(v)
    weights = list(by_weight)
    heapq.heapify(weights)
    done: set[int] = set()
    result: list[int] = []
    while weights:
        least = weights[0]
        entries = by_weight[least]
        v = None
        while entries and (v is None or v in done or least > incoming[v]):
            v = entries.popleft()
        if not entries:
            del by_weight[least]
            heapq.heappop(weights)
        if v is None or v in done:
            continue
        done.add(v)
        result.append(v)
        for t, w in edges[v]:
            if t in done or not w % GOAL_WEIGHT:
                continue
            incoming[t] -= w % GOAL_WEIGHT
            if incoming[t] not in by_weight:
                heapq.heappush(weights, incoming[t])
            by_weight[incoming[t]].append(t)
    return result

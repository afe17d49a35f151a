"""Graph algorithms shared by the translations and the checkers (no model in them)."""

from __future__ import annotations

from typing import Collection, Iterable, Sequence


def components(roots: Iterable[int], successors: Sequence[Sequence[int]],
               inside: Collection[int] | None = None) -> list[list[int]]:
    """Tarjan's strongly connected components (Tarjan 1972, "Depth-first search and linear graph
    algorithms", iterative) of the graph ``successors`` (node -> successors, visited in order),
    searched from ``roots`` in order and restricted to the nodes ``inside`` (all when None).

    The components come in the order Tarjan's search completes them: reverse topological (a
    component before every component that reaches it), each as its nodes were pushed on
    Tarjan's stack.
    """
    index: dict[int, int] = {}
    low: dict[int, int] = {}
    on_stack: dict[int, int] = {}
    stack: list[int] = []
    out: list[list[int]] = []
    for root in roots:
        if root in index:
            continue
        work = [(root, 0)]
        index[root] = low[root] = len(index)
        on_stack[root] = len(stack)
        stack.append(root)
        while work:
            v, i = work.pop()
            succ = successors[v]
            if i < len(succ):
                work.append((v, i + 1))
                w = succ[i]
                if inside is not None and w not in inside:
                    continue
                if w not in index:
                    index[w] = low[w] = len(index)
                    on_stack[w] = len(stack)
                    stack.append(w)
                    work.append((w, 0))
                elif w in on_stack:
                    low[v] = min(low[v], index[w])
                continue
            if low[v] == index[v]:
                scc = stack[on_stack[v]:]
                del stack[on_stack[v]:]
                for x in scc:
                    del on_stack[x]
                out.append(scc)
            if work:
                parent = work[-1][0]
                low[parent] = min(low[parent], low[v])
    return out

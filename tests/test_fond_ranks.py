"""The FOND search's least fixpoint by levels (``ranks``) against the fixpoint by its definition."""

from __future__ import annotations

import random

import pytest

from planners.backends.gr1.fond.ranks import INF, Moves, least_ranks


def _reference(n, moves, sources, in_z):
    """``mu Y``: iterate ``rank(i) = min(source, 1 + min/max over a move's successors)`` to a fixpoint."""
    rank = list(sources)
    changed = True
    while changed:
        changed = False
        for node, _, fair, succ in moves:
            if not in_z[node] or not all(in_z[t] for t in succ):
                continue
            r = (min if fair else max)(rank[t] for t in succ) + 1
            if r < rank[node]:
                rank[node], changed = r, True
    return rank


def _table(moves):
    t = Moves()
    for node, k, fair, succ in moves:
        t.add(node, k, fair, succ)
    return t


@pytest.mark.parametrize("compiled", [False, True], ids=["levels", "numba"])
def test_fair_and_adversarial_moves_by_hand(compiled):
    # 0 goal; 1 frontier at 5; node 2: fair {0, 3} -> 1; node 3: adversarial {0, 1} -> 6,
    # fair {2} -> 2; node 4: adversarial {2, 3} -> 3
    moves = [(2, 0, True, (0, 3)), (3, 0, False, (0, 1)), (3, 1, True, (2,)), (4, 0, False, (2, 3))]
    rank, best = least_ranks(_table(moves), [0.0, 5.0, INF, INF, INF], [True] * 5, compiled=compiled)
    assert rank == [0.0, 5.0, 1.0, 2.0, 3.0]
    assert best == [-1, -1, 0, 1, 0]


@pytest.mark.parametrize("compiled", [False, True], ids=["levels", "numba"])
def test_a_move_leaving_z_does_not_count(compiled):
    moves = [(1, 0, True, (0, 2)), (1, 1, False, (0,))]
    rank, best = least_ranks(_table(moves), [0.0, INF, INF], [True, True, False], compiled=compiled)
    assert rank[1] == 1.0 and best[1] == 1
    rank, best = least_ranks(_table(moves[:1]), [0.0, INF, INF], [True, True, False], compiled=compiled)
    assert rank[1] == INF and best[1] == -1


def test_random_graphs_agree_with_the_definition():
    """Both runs (levels and the compiled Dijkstra) against the definition, and with each other."""
    rng = random.Random(13)
    for _ in range(300):
        n = rng.randint(2, 30)
        sources = [0.0] + [float(rng.randint(0, 6)) if rng.random() < 0.2 else INF for _ in range(n - 1)]
        moves, ks = [], [0] * n
        for _ in range(rng.randint(0, 3 * n)):
            node = rng.randrange(1, n)
            succ = tuple(sorted(rng.sample(range(n), rng.randint(1, min(3, n)))))
            moves.append((node, ks[node], rng.random() < 0.5, succ))
            ks[node] += 1
        in_z = [True] + [rng.random() < 0.9 for _ in range(n - 1)]
        srcs = [s if z else INF for s, z in zip(sources, in_z)]
        srcs[0] = 0.0
        rank, best = least_ranks(_table(moves), srcs, in_z)
        assert rank == _reference(n, moves, srcs, in_z)
        assert least_ranks(_table(moves), srcs, in_z, compiled=True) == (rank, best)
        by_key = {(node, k): (fair, succ) for node, k, fair, succ in moves}
        for i, k in enumerate(best):
            if k >= 0:
                fair, succ = by_key[(i, k)]
                assert (min if fair else max)(rank[t] for t in succ) + 1 == rank[i]


def test_warm_ranks_kernel_compiles_only_when_the_cache_lacks_it(monkeypatch):
    from planners.backends.gr1.fond import ranks as ranks_module

    monkeypatch.setattr(ranks_module, "ranks_kernel_cached", lambda: True)
    assert ranks_module.warm_ranks_kernel() is False
    monkeypatch.setattr(ranks_module, "ranks_kernel_cached", lambda: False)
    assert ranks_module.warm_ranks_kernel() is True

"""A conjunctively partitioned transition relation and its image with early quantification.

Reference: R. K. Ranjan, A. Aziz, R. K. Brayton, B. Plessier, C. Pixley, "Efficient BDD
algorithms for FSM synthesis and verification", IWLS 1995 (clusters up to a size bound, a
quantification schedule); J. R. Burch, E. M. Clarke, D. E. Long, "Symbolic model checking
with partitioned transition relations", VLSI 1991. CUDD's ``Cudd_bddAndAbstract`` makes one
step of it; omega's and Slugs' images use the same monolithic-or-clustered choice.

For a relation ``R = C_1 & ... & C_n`` and quantified variables ``Q``,

    exists Q. R & T = exists Q_n. C_n & (... exists Q_1. C_1 & (exists Q_0. T))

where ``Q_i`` are the variables of ``Q`` that ``C_i`` mentions and no later cluster does
(``Q_0``: those no cluster mentions). Each step is one and-abstract on a smaller relation, and
a variable leaves as soon as nothing later reads it. The universal dual the controllable
predecessor needs, ``forall Q. ~R | E``, is ``~(exists Q. R & ~E)`` (a complement is free in
CUDD). Both are exact: ``exists`` distributes over ``&`` with a factor that does not mention
the variable.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Iterable, Sequence

#: Conjuncts are merged into one cluster while the cluster stays under this many nodes.
CLUSTER_NODES = 1_000


@dataclass(frozen=True)
class Partition:
    """Clusters in the order they are applied to a target, each with the variables quantified after it."""

    first: tuple[str, ...]                          # quantified before any cluster (in no cluster)
    clusters: tuple[tuple[Any, tuple[str, ...]], ...]

    def exists(self, mgr: Any, target: Any) -> Any:
        """``exists Q. R & target`` (the relational product, clusters applied in turn)."""
        u = mgr.exist(self.first, target) if self.first else target
        for rel, qvars in self.clusters:
            u = mgr.and_exists(rel, u, qvars)
        return u

    def forall(self, mgr: Any, target: Any) -> Any:
        """``forall Q. ~R | target`` (the dual product)."""
        return ~self.exists(mgr, ~target)

    def relation(self, mgr: Any) -> Any:
        """The monolithic relation ``C_1 & ... & C_n`` (for checks)."""
        u = mgr.true
        for rel, _ in self.clusters:
            u &= rel
        return u

    def mirrored(self, mgr: Any, pairs: Any) -> "Partition":
        """The same partition with current and next bits exchanged (``pairs``: bit -> primed bit)."""
        both = dict(pairs)
        both.update({v: k for k, v in pairs.items()})
        return Partition(tuple(both.get(v, v) for v in self.first),
                         tuple((mgr.swap(rel, pairs), tuple(both.get(v, v) for v in q))
                               for rel, q in self.clusters))


def partition(mgr: Any, conjuncts: Sequence[Any], qvars: Iterable[str],
              bound: int = CLUSTER_NODES) -> Partition:
    """Cluster ``conjuncts`` (their conjunction is the relation) and schedule ``qvars``.

    Order: greedily, the conjunct that lets the most quantified variables go (those no other
    remaining conjunct mentions) comes first, ties to the one that mentions fewer of them;
    consecutive conjuncts are then merged while the cluster has at most ``bound`` nodes.
    """
    q = set(qvars)
    items = [(u, mgr.support(u) & q) for u in conjuncts if u != mgr.true]
    order = []
    while items:
        def score(k: int) -> tuple[int, int]:
            others = set().union(*(s for i, (_, s) in enumerate(items) if i != k))
            return (-len(items[k][1] - others), len(items[k][1]))
        best = min(range(len(items)), key=score)
        order.append(items.pop(best)[0])
    merged: list[Any] = []
    for u in order:
        if merged and (merged[-1] & u).dag_size <= bound:
            merged[-1] = merged[-1] & u
        else:
            merged.append(u)
    supports = [mgr.support(u) & q for u in merged]
    clusters = []
    for k, rel in enumerate(merged):
        later = set().union(*supports[k + 1:])
        clusters.append((rel, tuple(sorted(supports[k] - later))))
    first = tuple(sorted(q - set().union(*supports)))
    return Partition(first, tuple(clusters))


def env_partition(enc: Any, conjuncts: list[Any], rho_e: Any, partitioned: str) -> Any:
    """ENV_TRANS (``conjuncts``, their conjunction ``rho_e``) as clusters with early quantification
    of the next inputs (``partition``), and mirrored; None where it stays monolithic.

    ``auto`` splits only a relation larger than ``CLUSTER_NODES``, ``on`` into one cluster
    per conjunct. Measured (README, "Dynamic navigation under 1 s"): on dynamic navigation (326
    nodes), the grid at N = 64 and switching case 9 the whole relation is one cluster under the
    bound, and split below it the fixpoint was slower; basicEvasion's (1,324 nodes, two clusters
    under ``auto``) was slower too; so the default is ``off``. Only ENV_TRANS is split:
    ``rho_s_out`` is small on every family measured (48-649 nodes) and core extraction
    (``cores.py``) replaces it in a copy of the game.
    """
    mgr = enc.mgr
    if partitioned == "off" or (partitioned == "auto" and rho_e.dag_size <= CLUSTER_NODES):
        return None
    part = partition(mgr, conjuncts, enc.next_inputs, 0 if partitioned == "on" else CLUSTER_NODES)
    if len(part.clusters) < 2:
        return None
    return part, part.mirrored(mgr, enc.prime_pairs)

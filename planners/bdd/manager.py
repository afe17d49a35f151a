"""The BDD manager: CUDD through ``dd.cudd`` (``dd.autoref`` as a logged fallback) and its relational products.

A controllable-predecessor step is one relational product: ``and_exists`` (conjoin and quantify
the system's next outputs in one CUDD call, ``Cudd_bddAndAbstract``) followed by ``or_forall``
(disjoin and universally quantify the environment's next inputs in one call; ``dd.cudd`` computes
it by the duality ``forall v. u | w = ~(exists v. ~u & ~w)``, again one ``Cudd_bddAndAbstract``).
With ``dd.autoref`` the same two products are written as conjoin-then-quantify, which is slower
but gives the same functions.

The wrapper is sealed: callers see BDD nodes and the operations below, never the ``dd`` manager,
so the fixpoint code reads the same on either package. Minterms are enumerated by one memoised
walk over the diagram (``minterms``), as integers, not one Python ``dict`` per assignment.
"""

from __future__ import annotations

import logging
import sys
import warnings
from typing import Any, Iterable, Mapping, Sequence

from .minterms import MintermWalks

log = logging.getLogger(__name__)

#: The manager kinds this package can use.
KINDS = ("cudd", "autoref")
#: Variable reordering: never, while the diagrams are small, or throughout.
REORDER_MODES = ("off", "warmup", "on")
#: Default memory estimate for CUDD: its unique table and cache grow up to this.
DEFAULT_MEMORY = 1 << 30
#: What CUDD is started with (``_start_cudd``); the estimate's loose limit is set afterwards.
START_MEMORY = 64 << 20
DD_NODE_BYTES = 40
"""``sizeof(DdNode)`` on a 64-bit build (CUDD 3)."""
#: Live nodes from which the ``warmup`` mode starts sifting.
WARMUP_NODES = 20_000
#: Initial computed-table slots (CUDD grows the cache when it helps; a big one costs start-up).
INITIAL_CACHE_SLOTS = 1 << 14
#: BDD variables (current and next bits) from which ``Manager.size_for`` starts CUDD with the whole
#: memory estimate: 64 state bits, where the issue's small specifications end.
LARGE_VARIABLES = 128


def _import_cudd() -> Any:
    """``dd.cudd``, with ``networkx`` imported lazily (on first use) instead of while ``dd`` loads.

    ``dd._utils`` imports ``networkx`` at its top level (0.2 s of start-up) for a few plotting
    helpers (``to_nx``) and reads an attribute of it at once, so a lazy module there would load
    at once. So the import of ``networkx`` is made to fail while ``dd.cudd`` loads (``dd`` then
    records it as absent), and afterwards ``dd`` is given a module that ``importlib.util.LazyLoader``
    loads on its first attribute access (``_lazy_networkx``): the helpers that need it still get it.
    """
    if "dd.cudd" in sys.modules or "networkx" in sys.modules:
        import dd.cudd as cudd
        return cudd
    sys.modules["networkx"] = None  # type: ignore[assignment]   # makes `import networkx` fail
    try:
        import dd.cudd as cudd
    finally:
        if sys.modules.get("networkx", 0) is None:
            del sys.modules["networkx"]
    _lazy_networkx()
    return cudd


def preload() -> None:
    """Import ``dd.cudd`` now (as ``Manager`` would), e.g. once before forking workers that all need it."""
    try:
        _import_cudd()
    except ImportError:
        pass                                    # Manager logs the fallback when it is made


def _lazy_networkx() -> None:
    """Give ``dd._utils`` a ``networkx`` that loads on first use (nothing when it is not installed)."""
    import importlib.util

    import dd._utils as dd_utils
    if getattr(dd_utils, "_nx", None) is not None or "networkx" in sys.modules:
        return
    spec = importlib.util.find_spec("networkx")
    if spec is None or spec.loader is None:
        return                                  # not installed: dd keeps its ImportError for to_nx
    spec.loader = importlib.util.LazyLoader(spec.loader)
    module = importlib.util.module_from_spec(spec)
    sys.modules["networkx"] = module
    spec.loader.exec_module(module)
    dd_utils._nx = module


def _start_cudd(cudd: Any, memory_bytes: int) -> Any:
    """A CUDD manager that behaves as one started with ``memory_bytes``, without reserving it at the start.

    CUDD derives from its memory estimate the unique table's loose limit (``loose_up_to``: the
    nodes up to which it grows the table before it collects garbage), and reserves address
    space in proportion at ``Cudd_Init`` (1 GB: about 17 MB, 7 ms of CPU and 15 ms of wall for
    its pages). A manager started with ``START_MEMORY`` and given the full estimate's loose limit
    grows and collects as the full one (``dd`` lifts the hard memory and cache limits of both)
    and starts in under 1 ms; so a small specification does not pay for a big one's tables.
    """
    start = min(memory_bytes, START_MEMORY)
    bdd = cudd.BDD(memory_estimate=start, initial_cache_size=INITIAL_CACHE_SLOTS)
    if start < memory_bytes:
        bdd.configure(loose_up_to=_loose_up_to(memory_bytes))
    return bdd


def _loose_up_to(memory_bytes: int) -> int:
    """CUDD's ``looseUpTo`` for an estimate (``Cudd_Init``: the estimate / sizeof(DdNode) / 4)."""
    return memory_bytes // DD_NODE_BYTES // 4


class Manager(MintermWalks):
    """One BDD manager (``dd.cudd`` or ``dd.autoref``) with the operations the solver needs."""

    def __init__(self, kind: str = "cudd", reorder: str | bool = False, memory_bytes: int = DEFAULT_MEMORY,
                 levels: Mapping[str, int] | None = None):
        """``levels``: an order (name -> level) that ``declare`` puts its variables in when it names them all."""
        self._levels = dict(levels) if levels else None
        self._cudd: Any = None
        if kind not in KINDS:
            raise ValueError(f"unknown BDD package {kind!r} (expected one of {', '.join(KINDS)})")
        self.kind = kind
        if kind == "cudd":
            try:
                cudd = _import_cudd()
            except ImportError:
                log.warning("dd.cudd is not available; falling back to dd.autoref (pure Python, slower)")
                self.kind = "autoref"
            else:
                self._cudd = cudd
                self._bdd: Any = _start_cudd(cudd, memory_bytes)
                self._and_exists = cudd.and_exists
                self._or_forall = cudd.or_forall
        if self.kind == "autoref":
            import dd.autoref as autoref
            self._bdd = autoref.BDD()
            self._and_exists = None
            self._or_forall = None
        self.reorder_mode = {True: "on", False: "off"}.get(reorder, reorder)  # type: ignore[arg-type]
        if self.reorder_mode not in REORDER_MODES:
            raise ValueError(f"unknown reordering mode {reorder!r} (expected one of {', '.join(REORDER_MODES)})")
        self._bdd.configure(reordering=False)
        self.true = self._bdd.true
        self.false = self._bdd.false
        self._warm_left = 0
        self._warm_budget = 0.0
        self._pending = False
        self._min_gain = 0.0
        self._ticks = 0
        self._next_check = 4
        self._last_check: int | None = None

    def start_reordering(self, pairs: Mapping[str, str], warmup_steps: int = 200,
                         warmup_seconds: float = 0.5, min_gain: float = 0.0, first_check: int = 4,
                         last_check: int | None = None) -> None:
        """Keep each bit next to its primed copy (a CUDD group) and enable sifting as configured.

        ``warmup``: once the diagrams pass ``WARMUP_NODES`` live nodes (looked at every 4th product,
        later every ``ticks // 8``; small specifications
        never do: sifting them costs more than it saves), sift once and then while the next
        ``warmup_steps`` products run or ``warmup_seconds`` of reordering time last, then keep
        that order; ``on``: sift throughout. With ``min_gain``, a first sift that removes less
        than that share of the live nodes ends the warm-up at once (the static order was good).
        ``first_check``: the product after which the diagrams are first looked at (1: a product
        that already passes ``WARMUP_NODES`` is sifted before the next can grow it further; the
        looks after it keep the schedule above, the 4th product first). ``last_check``: no warm-up
        starts after that many products (the static order is kept; None: no such limit).
        """
        if self.kind != "cudd":
            self._bdd.configure(reordering=self.reorder_mode == "on")   # dd.autoref: no groups
            return
        if self.reorder_mode == "off":
            return
        for cur in pairs:
            self._bdd.group({cur: 2})
        if self.reorder_mode == "on":
            self._bdd.configure(reordering=True)
            return
        self._pending = True
        self._warm_left = warmup_steps
        self._warm_budget = warmup_seconds
        self._min_gain = min_gain
        self._next_check = first_check
        self._last_check = last_check

    def tick(self) -> None:
        """One relational product done: start the warm-up when the diagrams grew, end it when its budget is spent."""
        if self._warm_left <= 0:
            return
        if self._pending:
            self._ticks += 1
            if self._ticks < self._next_check:
                return
            # CUDD's statistics scan the unique table and the cache (about 1 ms), more than a small
            # product: look at every 4th product at first, then at intervals of 1/8 of those done
            self._next_check = 4 if self._ticks < 4 else self._ticks + max(4, self._ticks // 8)
            live = self.nodes()["live"]
            if live < WARMUP_NODES:
                if self._last_check is not None and self._ticks >= self._last_check:
                    self._warm_left = 0              # the diagrams grew late: keep the static order
                return
            self._pending = False
            self._bdd.reorder()
            if self._min_gain and self.nodes()["live"] > (1 - self._min_gain) * live:
                self._warm_left = 0                  # the first sift gained little: keep the order
                return
            self._bdd.configure(reordering=True)
        self._warm_left -= 1
        if self._warm_left == 0 or (self._warm_left % 8 == 0 and self.reordering_seconds() > self._warm_budget):
            self._warm_left = 0
            self._bdd.configure(reordering=False)

    def end_warmup(self) -> None:
        """End the ``warmup`` mode's sifting now, if it started, and keep the order found (a warm-up
        still waiting for big diagrams goes on waiting)."""
        if self.reorder_mode != "warmup" or self._warm_left <= 0 or self._pending:
            return
        self._warm_left = 0
        self._bdd.configure(reordering=False)

    def reordering_seconds(self) -> float:
        """Time CUDD spent reordering so far."""
        if self.kind != "cudd":
            return 0.0
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return float(self._bdd.statistics()["reordering_time"])

    @property
    def bdd(self) -> Any:
        """The underlying ``dd`` manager, for a caller that needs an operation not wrapped here.

        The gr1 backend never reaches it (add the operation to this class instead); it stays
        for the other symbolic backends that were written against it.
        """
        return self._bdd

    # --- variables -------------------------------------------------------------------------
    def size_for(self, variables: int) -> bool:
        """Before any variable is declared: restart CUDD with the whole memory estimate when the
        specification has at least ``LARGE_VARIABLES`` BDD variables (True when it did).

        ``_start_cudd`` starts small and sets the estimate's loose limit, but CUDD derives one more
        threshold from the memory it was started with, 90 % of it (``maxmem``, no setter): once
        the tables pass it (the vault at N = 100 uses 60 MB of a 64 MB start), ``cuddRehash``
        prefers a garbage collection to a larger unique table, and each collection clears the
        cache's entries. A big specification pays the whole estimate's start (a few ms) instead.
        """
        if self._cudd is None or variables < LARGE_VARIABLES or len(self._bdd.vars):
            return False
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            full = int(self._bdd.configure()["loose_up_to"]) * DD_NODE_BYTES * 4   # the estimate (``_loose_up_to``)
        if full <= START_MEMORY:
            return False
        self._bdd = self._cudd.BDD(memory_estimate=full, initial_cache_size=INITIAL_CACHE_SLOTS)
        self._bdd.configure(reordering=False)
        self.true, self.false = self._bdd.true, self._bdd.false
        return True

    def declare(self, names: Iterable[str]) -> None:
        """Declare BDD variables in this order (the initial variable order), or in the manager's
        ``levels`` when they name every variable (another manager's order, e.g. after its sifting)."""
        names = list(names)
        self._bdd.declare(*names)
        if self._levels is None or self._cudd is None:
            return
        declared = list(self._bdd.vars)
        if all(v in self._levels for v in declared):
            ranked = sorted(declared, key=self._levels.__getitem__)
            self._cudd.reorder(self._bdd, {v: k for k, v in enumerate(ranked)})

    def levels(self) -> dict[str, int]:
        """The current variable order: each variable's level (0 on top)."""
        return dict(self._bdd.var_levels)

    def var(self, name: str) -> Any:
        """The BDD of one variable."""
        return self._bdd.var(name)

    def support(self, u: Any) -> frozenset[str]:
        """The variables ``u`` depends on."""
        return frozenset(self._bdd.support(u))

    # --- the relational products -----------------------------------------------------------
    def and_exists(self, u: Any, v: Any, qvars: Iterable[str]) -> Any:
        """``exists qvars. u & v`` in one pass (CUDD's and-abstract)."""
        if self._and_exists is not None:
            return self._and_exists(u, v, qvars)
        return self._bdd.exist(set(qvars), u & v)

    def or_forall(self, u: Any, v: Any, qvars: Iterable[str]) -> Any:
        """``forall qvars. u | v`` in one pass (the dual of and-abstract)."""
        if self._or_forall is not None:
            return self._or_forall(u, v, qvars)
        return self._bdd.forall(set(qvars), u | v)

    def xor(self, u: Any, v: Any) -> Any:
        """``u xor v``."""
        return self._bdd.apply("xor", u, v)

    def exist(self, qvars: Iterable[str], u: Any) -> Any:
        """``exists qvars. u``."""
        return self._bdd.exist(set(qvars), u)

    def forall(self, qvars: Iterable[str], u: Any) -> Any:
        """``forall qvars. u``."""
        return self._bdd.forall(set(qvars), u)

    # --- substitution ----------------------------------------------------------------------
    def swap(self, u: Any, pairs: Mapping[str, str]) -> Any:
        """Exchange each variable with its partner (priming a current-state set and back)."""
        swap = getattr(self._bdd, "_swap", None) if self.kind == "cudd" else None
        if swap is not None:      # dd.cudd's Cudd_bddSwapVariables (not public API; ``let`` below if it goes)
            return swap(u, dict(pairs))
        both = dict(pairs)
        both.update({v: k for k, v in pairs.items()})
        return self._bdd.let(both, u)

    def cube(self, values: Mapping[str, bool]) -> Any:
        """The conjunction of the literals ``values`` (built bottom-up by the package)."""
        return self._bdd.cube(dict(values))

    def cofactor(self, u: Any, values: Mapping[str, bool]) -> Any:
        """``u`` with the given variables fixed to constants."""
        if not values:
            return u
        return self._bdd.let(dict(values), u)

    # --- inspection ------------------------------------------------------------------------
    def count(self, u: Any, nvars: int) -> int:
        """Number of assignments of ``nvars`` variables (a superset of the support) satisfying ``u``."""
        if u == self.false:
            return 0
        return int(self._bdd.count(u, nvars=nvars))

    def pick_iter(self, u: Any, care: Iterable[str]) -> Iterable[dict[str, bool]]:
        """Every full assignment of ``care`` (which includes the support of ``u``) satisfying ``u``, lazily."""
        return self._bdd.pick_iter(u, care_vars=set(care))

    def pick_one(self, u: Any, care: Iterable[str]) -> dict[str, bool] | None:
        """One assignment of ``care`` (a superset of the support of ``u``) satisfying ``u``, None if none.

        One walk from the root, to the low child unless it is FALSE, the bits it skips False: a
        forced run decodes its one next state per step this way (``dd``'s ``pick_iter`` reads the
        support and recurses through a generator per node, about 1 ms on 200 bits).
        """
        if u == self.false:
            return None
        out = dict.fromkeys(care, False)
        if self.kind != "cudd":
            return next(iter(self.pick_iter(u, out)), None)
        false, v = self.false, u
        while v.var is not None:
            low = v.low if not v.negated else ~v.low
            if low != false:
                v = low
            else:
                out[v.var] = True
                v = v.high if not v.negated else ~v.high
        return out

    def implies(self, u: Any, v: Any) -> bool:
        """``u <= v`` (every assignment of ``u`` satisfies ``v``) without building ``u & ~v`` (CUDD's ``Cudd_bddLeq``)."""
        if self.kind == "cudd":
            return bool(u <= v)
        return (u & ~v) == self.false

    def pick_least(self, u: Any, bits: Sequence[str]) -> dict[str, bool] | None:
        """The least assignment of ``bits`` (a superset of the support of ``u``) satisfying ``u``,
        in the order of ``bits`` (False before True), None if none: the same whatever the variable
        order, so a play picked this way does not depend on sifting."""
        if u == self.false:
            return None
        out: dict[str, bool] = {}
        for b in bits:
            low = self._bdd.let({b: False}, u)
            out[b] = low == self.false
            u = self._bdd.let({b: True}, u) if out[b] else low
        return out

    def nodes(self) -> dict[str, int]:
        """Live and peak node counts of the manager."""
        if self.kind == "cudd":
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                st = self._bdd.statistics()
            return {"live": int(st["n_nodes"]), "peak": int(st.get("peak_live_nodes", st["n_nodes"]))}
        return {"live": len(self._bdd), "peak": len(self._bdd)}

    def dag_size(self, u: Any) -> int:
        """Nodes of one diagram."""
        return int(u.dag_size)

"""Attractor layers made without renaming: the mirrored ``mu Y`` of the world form (issue 17, the vault).

Reference: R. Bloem, B. Jobstmann, N. Piterman, A. Pnueli, Y. Sa'ar, "Synthesis of Reactive(1)
designs", JCSS 78(3), 2012, section 4: with every fairness assumption ``TRUE`` the inner
``nu X`` is one step, and (in the split form of ``game._rank``, a goal ``J`` on the current
state) the attractor of a goal is

    mu Y. F(Y),   F(Y) = (J & cpre(Z')) | (~J & Z & safe_pre & cpre(Y'))   (inside Z)

``game._attractor`` renames each layer ``Y_k`` to next bits for the next step; in the vault's
world form that renaming costs as much as the step's product (CUDD rebuilds layers of 25,000 to
29,000 nodes). Here, as in ``game._wait_fixpoint``, the steps alternate between the relations
and their mirror images (``cpre_mirrored``): ``Y_(k+1)`` is computed as a set of next states
from ``Y_k`` as a set of states, and the step after that maps it back, so no layer is renamed
while the fixpoint runs. It is the same sequence: from ``Y_0 = FALSE``, ``Y_k <= F(Y_k)`` by
induction (``F`` is monotone), so ``Y | F(Y)`` (``game._rank``'s ``new_y``) is ``F(Y)``. As the
layers only grow, ``Y_(k+1) = Y_(k-1)`` (the same form) means ``Y_k = Y_(k-1)``: the fixpoint,
found one step later than by comparing neighbours.

Each layer is kept in the form it was made in; a reader that wants the other form gets it
renamed once, when first read (``Layers.get``). The world form's readers (``WorldStrategy``'s
binary search over the targets, ``LiftedRanks.at``) read few layers, or read either form.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import Any, Iterator, Sequence


class Layers:
    """Attractor layers, each known as a set of states or of next states; the other form renamed on demand."""

    def __init__(self, game: Any):
        self.game = game
        self.forms: list[list[Any]] = []      # per layer: [plain or None, primed or None]

    def __len__(self) -> int:
        return len(self.forms)

    def add(self, u: Any, primed: bool) -> None:
        """A new top layer, in the form it was made in."""
        self.forms.append([None, u] if primed else [u, None])

    def keep_primed(self, k: int, primed: Any) -> None:
        """Keep layer ``k`` as the set of next states ``primed`` only (its plain form made again on demand)."""
        self.forms[k] = [None, primed]

    def drop_last(self) -> None:
        """Forget the top layer (it repeated the one below)."""
        self.forms.pop()

    def below(self, k: int, primed: bool) -> Any:
        """Layer ``k - 1`` in the given form (``FALSE`` below the first: the attractor starts there)."""
        return self.get(k - 1, primed) if k > 0 else self.game.mgr.false

    def known(self, k: int) -> tuple[Any, bool]:
        """Layer ``k`` in a form already built (the plain one when both are), and whether it is primed."""
        plain, primed = self.forms[k]
        return (plain, False) if plain is not None else (primed, True)

    def get(self, k: int, primed: bool) -> Any:
        """Layer ``k`` as a set of states (``primed`` False) or of next states, renamed once if needed."""
        forms = self.forms[k]
        i = int(primed)
        if forms[i] is None:
            forms[i] = self.game.prime(forms[1 - i])
        return forms[i]


class LazySequence(Sequence[Any], ABC):
    """A read-only sequence, one item per layer of ``self.layers``, made by ``item`` when read
    (indices and slices as a list's)."""

    layers: Any

    def __len__(self) -> int:
        return len(self.layers)

    def __getitem__(self, k: Any) -> Any:
        if isinstance(k, slice):
            return [self.item(i) for i in range(*k.indices(len(self)))]
        return self.item(range(len(self))[k])

    def __iter__(self) -> Iterator[Any]:
        return (self.item(k) for k in range(len(self)))

    @abstractmethod
    def item(self, k: int) -> Any:
        """Item ``k`` (``0 <= k < len(self)``)."""


class LayerView(LazySequence):
    """The layers in one form, as a read-only sequence (the ``ranks`` of a ``SysFixpoint``)."""

    def __init__(self, layers: Layers, primed: bool):
        self.layers, self.primed = layers, primed

    def item(self, k: int) -> Any:
        """Layer ``k`` in this view's form."""
        return self.layers.get(k, self.primed)

    def known(self, k: int) -> tuple[Any, bool]:
        """Layer ``k`` in a form already built, and whether it is primed (``Layers.known``)."""
        return self.layers.known(k)


class _PerAssumption(LazySequence):
    """A sequence with ``per`` equal items per layer, as ``game._rank`` makes one step path per
    fairness assumption (every one TRUE where the mirrored attractor runs, so the paths repeat)."""

    per: int

    def __len__(self) -> int:
        return len(self.layers) * self.per


class MirroredPaths(_PerAssumption):
    """``game._rank``'s step paths ``(Y_(k-1)', None, None)`` (no waiting): the step that made layer
    ``k`` reaches the layer below it (``Y_(-1) = FALSE``), renamed when read; ``per`` of them per
    layer, one per (TRUE) fairness assumption."""

    def __init__(self, layers: Layers, per: int = 1):
        self.layers, self.per = layers, per

    def item(self, k: int) -> Any:
        """Step path ``k``: of layer ``k // per``."""
        return (self.layers.below(k // self.per, True), None, None)


class LazyTargets(_PerAssumption):
    """``game._targets``' ``(progress, all)`` per step path, ``(J & Z') | Y_(k-1)'`` twice for layer
    ``k``, built when read (``per`` step paths per layer, as ``MirroredPaths``)."""

    def __init__(self, reach: Any, layers: Layers, per: int = 1):
        self.reach, self.layers, self.per = reach, layers, per
        self.cache: dict[int, tuple[Any, Any]] = {}

    def item(self, k: int) -> Any:
        """Target ``k``: of layer ``k // per`` (made once per layer)."""
        k //= self.per
        if k not in self.cache:
            live = self.reach | self.layers.below(k, True)
            self.cache[k] = (live, live)
        return self.cache[k]

    def hits(self, k: int, few: Any, few_plain: Any) -> bool:
        """Whether ``target_k`` meets ``few`` (as ``meet``, with nothing renamed: ``Y' & few`` is empty
        exactly when ``Y & few_plain`` is; ``few_plain`` may also be the renamed next states of a
        ``few`` that is one state times them, as ``world.WorldStrategy._one`` passes)."""
        false = self.layers.game.mgr.false
        if (self.reach & few) != false:
            return True
        k //= self.per
        if k == 0:
            return False
        layer, primed = self.layers.known(k - 1)
        return (layer & (few if primed else few_plain)) != false

    def meet(self, k: int, few: Any, few_plain: Any) -> Any:
        """``target_k & few`` for a small set ``few`` over next states (``few_plain`` the same, renamed),
        without renaming a layer: where ``Y_(k-1)`` is known as a set of states, ``Y_(k-1)' & few``
        is ``prime(Y_(k-1) & few_plain)``, a renaming of a set no larger than ``few``. Where
        ``few_plain`` is only the renamed next states of ``few = state & next states`` (``hits``),
        that part is not cut to ``state``: the caller cuts the result to it."""
        near = self.reach & few
        k //= self.per
        if k == 0:
            return near
        layer, primed = self.layers.known(k - 1)
        if primed:
            return near | (layer & few)
        return near | self.layers.game.prime(layer & few_plain)


class SplitTargets(LazySequence):
    """``game._targets``' ``(progress, all)`` pairs kept as their parts ``(Y', X', ~A)`` with
    ``reach = J & Z'`` (``progress = reach | Y'``, ``all = progress | (X' & ~A)``), built when read.

    Made where the goal and every ``~A`` read no next output, so ``strategy.positional`` can take
    each case set from products on the next-state sets ``Z'``, ``Y'``, ``X'`` alone
    (``exists y'. rho_s_out & (c & T) = c & exists y'. rho_s_out & T`` for a ``c`` without ``y'``)
    instead of on 54 sets of transitions (dynamic navigation).
    """

    def __init__(self, goal: Any, zp: Any, rows: Sequence[tuple[Any, Any, Any]]):
        self.goal, self.zp, self.rows = goal, zp, tuple(rows)
        self.layers = self.rows                  # one item per row (LazySequence's length)
        self._reach: Any = None
        self.cache: dict[int, tuple[Any, Any]] = {}

    @property
    def reach(self) -> Any:
        """``J & Z'``: the goal reached inside ``Z``."""
        if self._reach is None:
            self._reach = self.goal & self.zp
        return self._reach

    def item(self, k: int) -> Any:
        """Target ``k`` as ``(progress, all)``, made once."""
        if k not in self.cache:
            yp, xp, waiting = self.rows[k]
            live = self.reach | yp
            self.cache[k] = (live, live if waiting is None else live | (xp & waiting))
        return self.cache[k]


def applies(game: Any, j: int, y: Any, fair: Any) -> bool:
    """The mirrored attractor serves goal ``j``: a game that asks for it (``mirrored_layers``, the
    world form), from ``FALSE`` (no hint), no fair groups, a current-state goal, no waiting."""
    mgr = game.mgr
    return (getattr(game, "mirrored_layers", False) and y == mgr.false and fair is None
            and mgr.support(game.goals[j]).isdisjoint(game.enc.next_bits)
            and all(f == mgr.true for f in game.fairness))


def mirrored_attractor(game: Any, rnd: Any, j: int, stats: Any, deadline: Any
                       ) -> tuple[Any, MirroredPaths, LayerView]:
    """``mu Y. F(Y)`` for goal ``j`` alternately on the relations and their mirrors (module docstring):
    the fixpoint (a set of states), the step paths and the layers, lazily renamed."""
    mgr = game.mgr
    goal, goal_p = game.goals[j], rnd.goals_p[j]
    fixed = (goal & rnd.cz, goal_p & rnd.czp)          # plain, primed
    within = (rnd.zs & ~goal, rnd.zsp & ~goal_p)
    top = (rnd.z, rnd.zp)
    layers = Layers(game)
    last, before = mgr.false, None       # Y_k (in form ``primed``) and Y_(k-1) (the other form)
    primed = False
    while True:
        stats.y += 1
        stats.x += 1
        deadline.progress("gr1 fixpoint (Y iterations)", stats.y, None)
        if primed:                       # Y_k is a set of next states: Y_(k+1) as a set of states
            new = fixed[0] | game.cpre_within(last, within[0], stats)
        else:
            new = fixed[1] | game.cpre_mirrored(last, within[1], stats)
        primed = not primed
        if new == (before if before is not None else mgr.false):
            if before is not None:       # Y_(k+1) = Y_(k-1): Y_k repeated Y_(k-1)
                layers.drop_last()
            break
        layers.add(new, primed)
        before, last = last, new
        if new == top[int(primed)]:      # early detection: Y cannot grow past Z
            break
    y = layers.get(len(layers) - 1, False) if len(layers) else mgr.false
    return y, MirroredPaths(layers, max(1, len(game.fairness))), LayerView(layers, False)

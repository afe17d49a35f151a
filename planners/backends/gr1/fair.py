"""Fair outcomes (docs/fair.md): the fair controllable predecessor inside the GR(1) fixpoint.

An action marked ``EFFECT: fair ...`` has strongly fair outcomes: if it is taken infinitely
often in a state, each of its outcomes occurs infinitely often there (state-action fairness,
S. Sardina and N. D'Ippolito, "Towards fully observable non-deterministic planning as
assumption-based automatic synthesis", IJCAI 2015). Every other choice of the environment stays
adversarial. The translation (``adlne.translate_gr1.fair_outcome_parts``) gives one formula
``O_k`` per ``SYS`` tag and outcome number: the environment moves in which the fair action of
the current state takes outcome ``k``. Each ``O_k`` is a group of live edges in the sense of
S. Banerjee, R. Majumdar, K. Mallik, A.-K. Schmuck and S. Soudjani, "Fast symbolic algorithms
for omega-regular games under strong transition fairness", TheoretiCS 2023 (arXiv 2202.07480,
2022): when the group's source is visited infinitely often, some move of the group is taken
infinitely often (which one, the environment decides).

Their almost-sure predecessor, relative to the enclosing greatest fixpoint ``Z``, is

    fpre(Z, T) = cpre(Z') & OR_k (possible_k & forall x'. (rho_e & O_k -> exists y'. rho_s & T))

with ``possible_k = exists x'. rho_e & O_k``: every move of the environment lets the system stay
in ``Z``, and in some fair group every move lets it reach the target ``T``. It joins the
controllable predecessor of the least fixpoint of the Bloem et al. GR(1) formula
(``game.solve_game``):

    W = nu Z. AND_j mu Y. (OR_i nu X. Z & cpre((J_j & Z') | Y' | (X' & ~A_i))) | fpre(Z, (J_j & Z') | Y')

For one goal and no assumption that is the strong-cyclic fixpoint ``nu Z. mu Y. Goal | fpre(Z, Y)``
of A. Cimatti, M. Pistore, M. Roveri and P. Traverso, "Weak, strong, and strong cyclic planning
via symbolic model checking", Artificial Intelligence 147(1-2):35-84, 2003. The states added by
``fpre`` at a rank get the target ``(T, T | layer')``: the strategy moves to ``T`` where it can,
else into its rank's layer or a later one (all inside ``Z``); from a state visited infinitely often the fair group towards ``T`` is
taken infinitely often, so the rank decreases (Banerjee et al., the proof of their Theorem 3.3).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from adlne.gr1spec import GR1Spec
from adlne.limits import Deadline


@dataclass(frozen=True)
class FairGroups:
    """The fair groups ``O_k`` of a game: ``~(rho_e & O_k)`` and ``possible_k`` per group."""

    not_moves: tuple[Any, ...]     # ~(rho_e & O_k), over current and next bits
    possible: tuple[Any, ...]      # exists x'. rho_e & O_k, over current bits
    names: tuple[str, ...]

    def fpre(self, game: Any, stay: Any, target: Any, stats: Any, deadline: Deadline | None = None) -> Any:
        """``stay & OR_k (possible_k & forall x'. (rho_e & O_k -> exists y'. rho_s & target))``.

        ``stay`` is ``Z & safe_pre & cpre(Z')`` of the round: inside ``safe_pre`` the
        ``SYS_TRANS`` parts without next outputs already hold for every move of ``rho_e``.
        """
        mgr = game.mgr
        if stay == mgr.false:
            return stay
        stats.cpre += 1
        reach = mgr.and_exists(game.rho_s_out, target, game.enc.next_outputs)
        out = mgr.false
        for not_move, possible in zip(self.not_moves, self.possible):
            if deadline is not None:
                deadline.check("gr1 fixpoint (fair outcomes)")
            out |= stay & possible & mgr.or_forall(not_move, reach, game.enc.next_inputs)
        mgr.tick()
        return out

    def join_rank(self, game: Any, stay: Any, live_y: Any, yp: Any, layer: Any,
                  paths: list[tuple[Any, Any, Any]], stats: Any, deadline: Deadline | None = None) -> Any:
        """One ``Y`` step's fair states ``F = fpre(Z, live_y)`` outside ``layer``, joined to it.

        The step's target ``(live_y, live_y | layer')`` goes to ``paths`` (as ``(Y', layer', TRUE)``,
        ``game._targets``' form, with ``live_y = (J & Z') | Y'``): towards ``live_y``
        where the system can, else into the layer (a slip is retried at once). It is not
        restricted to ``F`` (a product of a current and a next set is a large BDD): every other
        state it covers is of a higher rank, for which both are progress. A fair state whose
        move cannot reach its layer is covered by a later rank's target; the last layer is ``Z``.
        """
        f = self.fpre(game, stay & ~layer, live_y, stats, deadline)
        if deadline is not None:
            deadline.check("gr1 fixpoint (fair outcomes)")
        layer |= f
        paths.append((yp, game.prime(layer), game.mgr.true))   # (Y', X', ~A): live_y, else the layer
        return layer


def fair_groups(spec: GR1Spec, game: Any, deadline: Deadline | None = None) -> FairGroups | None:
    """The fair groups of ``spec`` on ``game``'s encoding; None when the spec has no fair outcomes."""
    if not spec.fair_outcomes:
        return None
    mgr, enc = game.mgr, game.enc
    not_moves, possible = [], []
    for k, part in enumerate(spec.fair_outcomes):
        if deadline is not None:
            deadline.progress("gr1 encoding (fair outcomes)", k, len(spec.fair_outcomes))
        moves = game.rho_e & enc.formula(part.formula, deadline)
        not_moves.append(~moves)
        possible.append(mgr.exist(enc.next_inputs, moves))
    enc.clear_cache()
    return FairGroups(tuple(not_moves), tuple(possible), tuple(p.origin for p in spec.fair_outcomes))

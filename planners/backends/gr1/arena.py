"""The symbolic GR(1) game of one specification: its encoding into BDDs (``build_game``) and its sets (``Game``).

``build_game`` encodes the six parts of a ``GR1Spec`` (``encoding.Encoding``): ``rho_e`` (ENV_TRANS
with the input domains), ``rho_s`` split into the SYS_TRANS parts that read next outputs
(``rho_s_out``) and the others, whose ``forall x'. rho_e -> G`` is precomputed once
(``safe_pre``), the initial sets, goals and fairness assumptions, and the mirror images of the
relations (current and next bits exchanged) that ``game``'s inner loops alternate with. It then
starts CUDD's reordering warm-up (``Manager.start_reordering``) for the fixpoint that follows
(``game.solve_game``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from adlne.errors import BackendError
from adlne.expr import children, to_text
from adlne.gr1spec import GR1Spec, Part
from adlne.limits import Deadline

from .encoding import Encoding, conjoin
from .image import env_partition
from planners.bdd.manager import Manager

#: The reordering warm-up goes on only when its first sift removed at least this share of the
#: live nodes: on dynamic navigation (with ``order._loose_flags``) the first sift removes 11 %
#: and the warm-up then costs 0.7-1.0 s of CPU for a slower fixpoint; on the switching cases and
#: basicEvasion it removes 55-80 % and the warm-up runs as before.
WARMUP_MIN_GAIN = 0.25

#: The warm-up looks at the diagrams from the first product on (not the fourth): on
#: fastslow_ICRA the third product's waiting step grew 33,000 live nodes to 257,000 under the
#: static order before the first look, and sifting those cost 0.55 s; sifted after the first
#: product (33,000 nodes) the peak stays there (CPU in process 0.9 -> 0.25 s).
WARMUP_FIRST_CHECK = 1

#: No warm-up starts after this many products: where the diagrams pass ``WARMUP_NODES`` only
#: late, they grew with the game's sets under a static order that was good, and the sift costs
#: more than it gains (dynamic navigation and switching case 8 cross at the 40th product: CPU
#: in process 3.34 -> 3.08 s, mean of 9 runs each under load 4.6, and 0.47 -> 0.36 s); fastslow_ICRA,
#: basicEvasion and switching cases 4, 5, 6 and 9 cross by the 12th and sift as before; the
#: grid (about 2,000 live nodes) and the vault never cross.
WARMUP_LAST_CHECK = 24


@dataclass
class Stats:
    """Counters of one synthesis run."""

    cpre: int = 0
    epre: int = 0
    z: int = 0
    y: int = 0
    x: int = 0
    seconds: dict[str, float] = field(default_factory=dict)
    reachable: dict[str, Any] | None = None   # reach.restricted's findings, where the game was cut to them


@dataclass(frozen=True)
class Game:
    """The symbolic game of one specification (every set includes the domain constraints)."""

    enc: Encoding
    rho_e: Any
    rho_s: Any
    not_rho_e: Any
    not_rho_s: Any
    rho_s_out: Any      # the SYS_TRANS parts that read next outputs, and the output domains
    safe_pre: Any       # forall x'. rho_e -> (the SYS_TRANS parts that read no next output)
    mirror: tuple[Any, Any]   # rho_s_out and ~rho_e with current and next bits exchanged
    theta_e: Any
    theta_s: Any
    dom: Any
    dom_inputs: Any
    goals: tuple[Any, ...]
    fairness: tuple[Any, ...]
    goal_names: tuple[str, ...]
    fairness_names: tuple[str, ...]
    env_parts: Any = None     # image.Partition of rho_e and its mirror, where rho_e is split (else None)

    @property
    def mgr(self) -> Manager:
        """The BDD manager."""
        return self.enc.mgr

    def prime(self, u: Any) -> Any:
        """A set of states as a set of next states, and back (the renaming is its own inverse)."""
        return self.mgr.swap(u, self.enc.prime_pairs)

    def cpre(self, target: Any, stats: Stats) -> Any:
        """States from which the system forces a transition in ``target`` (one relational product).

        ``rho_s = G & P`` where ``G`` (no next outputs) moves out of ``exists y'`` and, as
        ``forall x'`` distributes over ``&``, into the precomputed ``safe_pre``.
        """
        return self.cpre_within(target, self.safe_pre, stats)

    def cpre_within(self, target: Any, within: Any, stats: Stats) -> Any:
        """``within & cpre(target)``, for a ``within`` already inside ``safe_pre``."""
        stats.cpre += 1
        e = self.mgr.and_exists(self.rho_s_out, target, self.enc.next_outputs)
        if self.env_parts is not None:
            out = within & self.env_parts[0].forall(self.mgr, e)
        else:
            out = within & self.mgr.or_forall(self.not_rho_e, e, self.enc.next_inputs)
        self.mgr.tick()
        return out

    def cpre_mirrored(self, target: Any, within_next: Any, stats: Stats) -> Any:
        """``prime(within & cpre(prime(target)))`` computed on the mirrored relations: no renaming."""
        stats.cpre += 1
        rho_s_out, not_rho_e = self.mirror
        e = self.mgr.and_exists(rho_s_out, target, self.enc.cur_outputs)
        if self.env_parts is not None:
            out = within_next & self.env_parts[1].forall(self.mgr, e)
        else:
            out = within_next & self.mgr.or_forall(not_rho_e, e, self.enc.cur_inputs)
        self.mgr.tick()
        return out

    def epre(self, target: Any, stats: Stats) -> Any:
        """States from which the environment forces a transition in ``target`` (the dual product).

        With ``rho_s = G & P`` as in ``cpre``: ``exists x'`` distributes over ``|``, so the
        moves that break ``G`` contribute the precomputed ``~safe_pre``.
        """
        stats.epre += 1
        a = self.mgr.or_forall(~self.rho_s_out, target, self.enc.next_outputs)
        if self.env_parts is not None:
            out = ~self.safe_pre | self.env_parts[0].exists(self.mgr, a)
        else:
            out = ~self.safe_pre | self.mgr.and_exists(self.rho_e, a, self.enc.next_inputs)
        self.mgr.tick()
        return out

    def initial_ok(self, winning: Any) -> bool:
        """For every initial input valuation some initial output valuation is winning."""
        mgr = self.mgr
        u = ~self.theta_e | (self.theta_s & winning)
        u = mgr.exist(self.enc.cur_outputs, u)
        return mgr.forall(self.enc.cur_inputs, u) == mgr.true

    def state_count(self, u: Any) -> int:
        """Number of full valuations (all inputs and outputs) in a set of states."""
        return self.mgr.count(u & self.dom, len(self.enc.cur_bits))


def _conj(enc: Encoding, parts: tuple[Part, ...], deadline: Deadline) -> Any:
    """The conjunction of the formulas of ``parts`` (balanced), one deadline check per formula."""
    return conjoin(enc.mgr, _formulas(enc, parts, deadline))


def _formulas(enc: Encoding, parts: tuple[Part, ...], deadline: Deadline) -> list[Any]:
    """The BDDs of the formulas of ``parts``, one deadline check per formula."""
    items = []
    for k, p in enumerate(parts):
        deadline.progress("gr1 encoding", k, len(parts))
        items.append(enc.formula(p.formula, deadline))
    return items


def short_text(f: Any, limit: int = 120) -> str:
    """Infix text of a formula, cut at ``limit`` characters (and never built for huge trees)."""
    stack, size = [f], 0
    while stack:
        size += 1
        if size > 4 * limit:
            return "(a formula too long to show)"
        stack.extend(children(stack.pop()))
    text = to_text(f)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def part_name(p: Part, kind: str, index: int) -> str:
    """A readable name of one formula of a part."""
    text = short_text(p.formula)
    origin = f" ({p.origin})" if p.origin else ""
    return f"{kind} {index + 1}: {text}{origin}"


def build_game(spec: GR1Spec, mgr: Manager, heuristic_order: bool = True,
               deadline: Deadline | None = None, partitioned: str = "off") -> Game:
    """Encode a specification: domains, the two transition relations, initial sets and liveness.

    ``partitioned`` (``off``, ``auto``, ``on``): ENV_TRANS kept as clusters (``image.env_partition``);
    ``off`` by default, as no family measured gained from it."""
    deadline = deadline or Deadline.never()
    enc = Encoding(spec, mgr, heuristic_order, deadline)
    env_conjuncts = _formulas(enc, spec.env_trans, deadline) + [enc.domain(v, True) for v in enc.inputs]
    rho_e = conjoin(mgr, list(env_conjuncts))
    _check_env_trans(enc, spec, rho_e)
    dom_x, dom_y = enc.domains(enc.inputs, False), enc.domains(enc.outputs, False)
    rho_s_out, rho_s_in = _split_sys_trans(enc, spec, deadline)
    rho_s = rho_s_out & rho_s_in
    safe_pre = mgr.or_forall(~rho_e, rho_s_in, enc.next_inputs)
    theta_e = _conj(enc, spec.env_init, deadline) & dom_x
    theta_s = _conj(enc, spec.sys_init, deadline) & dom_y
    goals = tuple(enc.formula(p.formula, deadline) for p in spec.sys_liveness) or (mgr.true,)
    fairness = tuple(enc.formula(p.formula, deadline) for p in spec.env_liveness) or (mgr.true,)
    goal_names = tuple(part_name(p, "Goal", k) for k, p in enumerate(spec.sys_liveness)) or ("Goal: TRUE",)
    fair_names = (tuple(part_name(p, "Fairness", k) for k, p in enumerate(spec.env_liveness))
                  or ("Fairness: TRUE",))
    enc.clear_cache()
    mirror = (mgr.swap(rho_s_out, enc.prime_pairs), mgr.swap(~rho_e, enc.prime_pairs))
    env_parts = env_partition(enc, env_conjuncts, rho_e, partitioned)
    mgr.start_reordering(enc.prime_pairs, min_gain=WARMUP_MIN_GAIN, first_check=WARMUP_FIRST_CHECK,
                         last_check=WARMUP_LAST_CHECK)
    return Game(enc, rho_e, rho_s, ~rho_e, ~rho_s, rho_s_out, safe_pre, mirror, theta_e, theta_s,
                dom_x & dom_y, dom_x, goals, fairness, goal_names, fair_names, env_parts)


def _check_env_trans(enc: Encoding, spec: GR1Spec, rho_e: Any) -> None:
    """ENV_TRANS may not read a next output (the system moves second); name the first part that does."""
    next_out = set(enc.next_outputs)
    if enc.mgr.support(rho_e).isdisjoint(next_out):
        return
    for p in spec.env_trans:
        bad = enc.mgr.support(enc.formula(p.formula)) & next_out
        if bad:
            name = enc.unprime_names[min(bad)].split("@")[0]
            raise BackendError(f"ENV_TRANS may not read the next value of an output ({name}'): "
                               f"{short_text(p.formula)}")


def _split_sys_trans(enc: Encoding, spec: GR1Spec, deadline: Deadline) -> tuple[Any, Any]:
    """SYS_TRANS as (the parts that read next outputs, with the output domains; the other parts)."""
    next_out = set(enc.next_outputs)
    reads_out, others = [enc.domains(enc.outputs, True)], []
    for k, p in enumerate(spec.sys_trans):
        deadline.progress("gr1 encoding", k, len(spec.sys_trans))
        u = enc.formula(p.formula, deadline)
        (others if enc.mgr.support(u).isdisjoint(next_out) else reads_out).append(u)
    return conjoin(enc.mgr, reads_out), conjoin(enc.mgr, others)

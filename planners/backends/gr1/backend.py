"""The ``gr1`` backend: options, the synthesis pipeline, and the ``Result`` it reports.

Pipeline: encode (``encoding``/``arena.build_game``), solve the fixpoint (``game.solve_game``),
then either extract the strategy (its size, the forced run as a plan, exports) or compute the
environment's counter-strategy and a witness (``counter``). Turn model: Mealy, as Slugs (the
environment picks next inputs, the system answers having seen them). Initial states: realizable
when for every initial environment state there is an initial system choice that wins.
"""

from __future__ import annotations

import logging
import time
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Callable, Iterator, Mapping

from adlne.expr import holds
from adlne.gr1spec import GR1Spec
from adlne.limits import Deadline, LimitLike
from planners.base import Capabilities, Option, Result, Status, parse_bool, parse_options, run_checked

from .fair import fair_groups
from .arena import Stats, build_game
from .game import SysFixpoint, solve_game
from .image import CLUSTER_NODES
from .world import applicability, solve_world
from planners.bdd.manager import KINDS, REORDER_MODES, WARMUP_NODES, Manager
from .strategy import Strategy, StrategyError

if TYPE_CHECKING:
    from adlne.model import Model

log = logging.getLogger(__name__)

TURN_MODEL = "Mealy: the environment picks its next inputs, then the system answers having seen them"
INITIAL_SEMANTICS = "for every initial environment state there is an initial system choice that wins"
ORDERS = ("heuristic", "declaration")
PARTITIONS = ("off", "auto", "on")


def _positive_int(text: str) -> int:
    try:
        value = int(text.strip())
    except ValueError:
        raise ValueError(f"expected a non-negative integer, got {text!r}") from None
    if value < 0:
        raise ValueError(f"expected a non-negative integer, got {text!r}")
    return value


def _reorder_mode(text: str) -> str:
    t = text.strip().lower()
    if t in REORDER_MODES:
        return t
    try:
        return "on" if parse_bool(t) else "off"
    except ValueError:
        raise ValueError(f"expected one of {', '.join(REORDER_MODES)} (or a Boolean), got {text!r}") from None


def _choice(name: str, choices: tuple[str, ...]) -> Any:
    def parse(text: str) -> str:
        t = text.strip().lower()
        if t not in choices:
            raise ValueError(f"expected one of {', '.join(choices)}, got {text!r}")
        return t
    parse.__name__ = f"parse_{name}"
    return parse


OPTIONS: dict[str, Option] = {
    "realizability_only": Option(False, parse_bool, "decide realizability only: stop as soon as an "
                                 "initial state is lost and extract no strategy"),
    "reorder": Option("warmup", _reorder_mode, "dynamic variable reordering (CUDD group sifting): "
                      f"off, warmup (from {WARMUP_NODES} live nodes on, for a while, then fixed) or on "
                      "(throughout)", REORDER_MODES),
    "recycle": Option(True, parse_bool, "fixpoint recycling: start each inner greatest fixpoint "
                      "from the previous outer round"),
    "world": Option(True, parse_bool, "solve deterministic games whose system only picks actions (ADLnE "
                    "planning problems) on sets of worlds, the action quantified inside the predecessor "
                    "(world.py); false keeps the sets over (world, action)"),
    "strategy_json": Option("", str, "write the explicit strategy as JSON (Slugs' --jsonOutput shape)"),
    "strategy_dot": Option("", str, "write the explicit strategy as Graphviz DOT"),
    "order": Option("heuristic", _choice("order", ORDERS), "static variable order: heuristic (outputs first, "
                    "inputs by FORCE) or declaration (outputs first, inputs as declared)", ORDERS),
    "partition": Option("off", _choice("partition", PARTITIONS), "ENV_TRANS as one relation (off) or as "
                        "clusters with early quantification of the next inputs: auto (only a relation over "
                        f"{CLUSTER_NODES} nodes) or on (one cluster per conjunct); off by default, as it paid "
                        "on no family measured (image.py)", PARTITIONS),
    "reachable": Option(False, parse_bool, "solve the game on the states reachable from the initial states "
                        "only (reach.py: the same answer and strategy from the initial states); off by default, "
                        "as it paid on some families and lost on others (docs/performance/gr1.md)"),
    "bdd": Option("cudd", _choice("bdd", KINDS), "BDD package: cudd (dd.cudd) or autoref (pure Python)", KINDS),
    "max_strategy_states": Option(100_000, _positive_int, "largest explicit automaton to build"),
    "minimize": Option(False, parse_bool, "minimise the explicit strategy (its Mealy machine's "
                       "bisimulation quotient, then compatible memory states merged) and report and "
                       "export the small machine"),
    # FOND PDDL problems (planners.backends.gr1.fond)
    "solution": Option("strong-cyclic", _choice("solution", ("strong-cyclic", "strong")),
                       "FOND PDDL: the kind of policy (strong-cyclic: oneof outcomes fair; strong: acyclic)",
                       ("strong-cyclic", "strong")),
    "policy": Option("", str, "FOND PDDL: write the policy to this file (JSON when it ends with .json, "
                     "PRP-style text otherwise)"),
    "fond": Option("explicit", _choice("fond", ("explicit", "game")), "FOND PDDL: explicit (the exact "
                   "explicit-state search of gr1.fond) or game (the BDD game: strong solvability only)",
                   ("explicit", "game")),
}


@dataclass
class Synthesis:
    """Everything one run produced (the strategy, or the evidence against one)."""

    strategy: Strategy
    stats: Stats
    details: dict[str, Any] = field(default_factory=dict)


def synthesize_spec(spec: GR1Spec, options: Mapping[str, Any], deadline: LimitLike = None,
                    on_fixpoint: Callable[[Manager], None] | None = None) -> Synthesis:
    """Run the pipeline on a parsed-options dict; raises ``TimeLimitExceeded`` on the time limit.

    ``on_fixpoint(manager)`` is called once the fixpoint is decided (its reordering warm-up over),
    before the strategy or the counter-strategy is extracted.
    """
    deadline = Deadline.of(deadline)
    stats = Stats()
    details: dict[str, Any] = {"turn_model": TURN_MODEL, "initial_semantics": INITIAL_SEMANTICS}
    with _phase(stats, "encode"):
        mgr = Manager(options["bdd"], options["reorder"])
        details["bdd"] = mgr.kind
        if mgr.kind != options["bdd"]:
            details["bdd_fallback"] = f"{options['bdd']} unavailable, used {mgr.kind}"
        game = build_game(spec, mgr, options["order"] == "heuristic", deadline, partitioned=options["partition"])
        if game.env_parts is not None:
            details["env_trans_clusters"] = len(game.env_parts[0].clusters)
        fair = fair_groups(spec, game, deadline)
    details["variables"] = {"inputs": len(spec.inputs), "outputs": len(spec.outputs),
                            "bits": len(game.enc.cur_bits)}
    if fair is not None:
        details["fair_outcomes"] = list(fair.names)
    with _phase(stats, "fixpoint"):
        fix = None
        if options["world"] and fair is None:
            reason = applicability(game, deadline)
            details["world_form"] = f"not used: {reason}" if reason else "used"
            if not reason:
                fix = solve_world(game, stats, deadline, recycle=options["recycle"],
                                  targets=not options["realizability_only"])
        if fix is None:
            fix = solve_game(game, stats, deadline, recycle=options["recycle"],
                             targets=not options["realizability_only"], fair=fair, reachable=options["reachable"])
            if stats.reachable is not None:
                details["reachable"] = stats.reachable
    if on_fixpoint is not None:
        on_fixpoint(mgr)
    if fix.realizable:
        strategy = Strategy(spec, game, fix, stats, deadline=deadline)
        details["winning_initial_states"] = strategy.winning_initial_count()
        if not options["realizability_only"]:
            _extract(strategy, options, details, deadline)
    elif fair is not None:
        strategy = _refute_fair(spec, game, stats, details, deadline, fair)
    else:
        strategy = _refute(spec, game, stats, details, deadline)
    strategy.deadline = None          # later lazy work (a controller) is not under this limit
    details["cpre_calls"] = stats.cpre
    if stats.epre:
        details["epre_calls"] = stats.epre
    details["iterations"] = {"z": stats.z, "y": stats.y, "x": stats.x}
    details["bdd_nodes"] = mgr.nodes()
    details["seconds"] = {k: round(v, 6) for k, v in stats.seconds.items()}
    return Synthesis(strategy, stats, details)


@contextmanager
def _phase(stats: Stats, name: str) -> Iterator[None]:
    """Time one phase of the pipeline into ``stats.seconds``."""
    t = time.perf_counter()
    try:
        yield
    finally:
        stats.seconds[name] = stats.seconds.get(name, 0.0) + time.perf_counter() - t


def _extract(strategy: Strategy, options: Mapping[str, Any], details: dict[str, Any], deadline: Deadline) -> None:
    """The strategy (positional, determinised), its automaton's size, and the minimal machine and exports."""
    stats = strategy.stats
    with _phase(stats, "strategy"):
        strategy.steps  # the positional, determinized strategy per goal
    with _phase(stats, "automaton"):
        details["strategy_states"] = strategy.size(deadline)
    if not (options["minimize"] or options["strategy_json"] or options["strategy_dot"]):
        return
    from .export import build_automaton, write_exports
    from .minimize import write_machine

    with _phase(stats, "export"):
        try:
            aut = build_automaton(strategy, options["max_strategy_states"], deadline)
        except StrategyError as exc:
            log.warning("strategy not built: %s", exc)
            details["export_skipped"] = f"{exc} (option max_strategy_states)"
            return
    machine = None
    if options["minimize"]:
        with _phase(stats, "minimize"):
            machine = strategy.minimal_machine(aut, deadline)
        details["minimized_states"] = machine.states
    with _phase(stats, "write"):
        paths = [p for p in (options["strategy_json"], options["strategy_dot"]) if p]
        if paths:
            if machine is not None:
                write_machine(machine, options["strategy_json"], options["strategy_dot"])
            else:
                write_exports(strategy, options["strategy_json"], options["strategy_dot"],
                              options["max_strategy_states"], deadline, aut)
            details["exported"] = paths


def _refute(spec: GR1Spec, game: Any, stats: Stats, details: dict[str, Any], deadline: Deadline) -> Strategy:
    """Unrealizable: the environment's counter-strategy and a witness play."""
    from .counter import build_witness, env_fixpoint

    with _phase(stats, "counter"):
        counter = env_fixpoint(game, stats, deadline)
        winning = game.dom & ~counter.region
        fix = SysFixpoint(winning, False, True, (), ())
        witness = build_witness(spec, game, counter, stats, deadline)
        strategy = Strategy(spec, game, fix, stats, witness=witness, counter=counter)
        details["winning_initial_states"] = strategy.winning_initial_count()
        details["witness"] = witness.as_dict()
        details["witness_text"] = witness.text()
    return strategy


def _refute_fair(spec: GR1Spec, game: Any, stats: Stats, details: dict[str, Any], deadline: Deadline,
                 fair: Any) -> Strategy:
    """Unrealizable with fair outcomes: the whole fair winning region; no counter-strategy (fair.py)."""
    with _phase(stats, "counter"):
        fix = solve_game(game, stats, deadline, stop_early=False, fair=fair)
        strategy = Strategy(spec, game, SysFixpoint(fix.winning, False, True, (), ()), stats)
        details["winning_initial_states"] = strategy.winning_initial_count()
        details["witness"] = ("none: the environment's counter-strategy under fair outcomes is not "
                              "computed (docs/fair.md)")
    return strategy


def plan_of(strategy: Strategy, model: Model, deadline: Deadline | None = None) -> tuple[tuple[str, ...] | None, str]:
    """The forced run from the initial state as action names until every Goal has held.

    With one Goal that is the run until the Goal holds; with several, the strategy's cycle
    through the goals, until each of them has held at least once (the run's states in order).
    """
    if not model.goals:
        return None, "the model has no Goal"
    pending = [g.formula for g in model.goals]

    def reached(state: dict[str, int]) -> bool:
        pending[:] = [g for g in pending if not holds(g, state)]
        return not pending

    try:
        run = strategy.forced_run(reached, deadline=deadline)
    except KeyError as exc:
        return None, f"the Goal reads {exc.args[0]}, which is not a variable of the game"
    if not run.forced:
        return None, run.reason
    actions = [o.name for o in strategy.spec.outputs if strategy.tag_of(o.name) is not None]
    plan = []
    for state in run.states[:-1]:
        names = [n for n in (strategy.action_name(o, state[o]) for o in actions) if n is not None]
        if names:
            plan.append(" || ".join(names))
    return tuple(plan), ""


class GR1Backend:
    """Symbolic GR(1) synthesis on BDDs (``dd.cudd``): strategies, plans of forced runs, witnesses."""

    name = "gr1"
    description = ("GR(1) reactive synthesis on BDDs (CUDD): winning strategies with a goal counter, "
                   "the forced run as a plan, counter-strategy witnesses")
    capabilities = Capabilities(environment=True, nondeterminism=True, integers=True, costs=False,
                                several_goals=True, parallel_sys_tags=True, fair_outcomes=True)
    options = OPTIONS

    def __init__(self) -> None:
        # the problem last solved and the variable order its synthesis ended with: its assumption
        # checks, run after the answer in a fork of this process, start from that order
        self._answered: tuple[Any, dict[str, int]] | None = None
        self._after_fixpoint: Callable[[bool], None] | None = None

    def _solve(self, model: Model, options: Mapping[str, Any], deadline: Deadline) -> Result:
        """Translate the model (spec section 6) and synthesize; a FOND PDDL problem goes to ``fond``."""
        from .fond.solve import fond_route, game_reading, solve_fond
        if options["fond"] == "explicit":              # with fond=game the reader's fairness option decides
            if fond_route(model, options["solution"]):
                return solve_fond(model, options, deadline, self.name)
            model = game_reading(model, options["solution"])
        from adlne.translate_gr1 import to_gr1
        return self._run(to_gr1(model), options, deadline, model)

    def solve_spec(self, spec: GR1Spec, options: Mapping[str, str] | None = None,
                   deadline: LimitLike = None, file: str = "") -> Result:
        """Solve a specification directly (an imported Slugs file); options as ``KEY=VALUE`` text."""
        limit = Deadline.of(deadline)
        return run_checked(self, None, options, lambda opts: self._run(spec, opts, limit, None),
                           file=file or spec.name)

    def synthesize(self, problem: Model | GR1Spec, options: Mapping[str, str] | None = None,
                   deadline: LimitLike = None) -> Strategy:
        """The strategy object (``planners.base.Strategy``: ``winning_states``, ``start``/``step``, ``as_automaton``) of a problem."""
        opts = parse_options(self, options or {})
        opts["realizability_only"] = False
        if isinstance(problem, GR1Spec):
            spec = problem
        else:
            from adlne.translate_gr1 import to_gr1
            spec = to_gr1(problem)
        return synthesize_spec(spec, opts, deadline).strategy

    def explain(self, problem: Model | GR1Spec, options: Mapping[str, str] | None = None,
                deadline: LimitLike = None, cores: int = 1) -> Any:
        """Minimal unrealizable cores (up to ``cores``) and the story of the counter-play (``explain``)."""
        from .explain import explain_checked
        return explain_checked(self, problem, options, deadline, cores)

    def after_fixpoint(self, call: Callable[[bool], None] | None) -> None:
        """Have the next synthesis call ``call(sifted)`` once, when its fixpoint is decided (None: not).

        ``sifted``: its manager reordered the variables, so the order it ended with is no longer
        the static one the checks started from. ``planners solve`` then starts the checks it
        forked beside the synthesis again, from that order (as after the answer): fastslow_ICRA's
        checks from the static order sifted again for 0.4-0.55 s, longer than its whole answer,
        against 0.06-0.13 s from the fixpoint's order.
        """
        self._after_fixpoint = call

    def _fixpoint_done(self, problem: Any) -> Callable[[Manager], None] | None:
        """The ``on_fixpoint`` of a synthesis of ``problem``: records its order, then makes the call."""
        call, self._after_fixpoint = self._after_fixpoint, None
        if call is None:
            return None

        def done(mgr: Manager) -> None:
            self._answered = (problem, mgr.levels()) if mgr.kind == "cudd" else None
            call(mgr.reordering_seconds() > 0)
        return done

    def prepare_checks(self) -> None:
        """Import what the synthesis and the assumption checks share (``dd.cudd``, ``separation``)
        once, before ``planners solve`` forks the checks to run beside the synthesis."""
        from planners.bdd.manager import preload

        from . import separation  # noqa: F401
        preload()

    def check_assumptions(self, problem: Model | GR1Spec, options: Mapping[str, str] | None = None,
                          deadline: LimitLike = None) -> tuple[Any, ...]:
        """Well-separation and vacuity warnings (``separation``); raises ``TimeLimitExceeded``."""
        from .separation import assumption_findings
        opts = parse_options(self, options or {})
        answered = self._answered
        levels = answered[1] if answered is not None and answered[0] is problem and opts["bdd"] == "cudd" else None
        return assumption_findings(problem, opts, Deadline.of(deadline), levels)

    def _run(self, spec: GR1Spec, options: Mapping[str, Any], deadline: Deadline,
             model: Model | None) -> Result:
        start = time.perf_counter()
        syn = synthesize_spec(spec, options, deadline, self._fixpoint_done(model if model is not None else spec))
        mgr = syn.strategy.game.mgr
        self._answered = (model if model is not None else spec, mgr.levels()) if mgr.kind == "cudd" else None
        details = syn.details
        file = model.file if model else spec.name
        seconds = time.perf_counter() - start
        if not syn.strategy.realizable:
            return Result(Status.UNREALIZABLE, self.name, seconds=seconds, details=details, file=file)
        plan = None
        if model is not None and not options["realizability_only"]:
            plan, why = plan_of(syn.strategy, model, deadline)
            if plan is None:
                details["plan"] = f"no plan: {why}"
        # attractor-rank moves give a shortest run to a single Goal when nothing else moves
        shortest = plan is not None and model is not None and len(model.goals) == 1 \
            and not model.has_environment
        return Result(Status.REALIZABLE, self.name, plan=plan, length=None if plan is None else len(plan),
                      seconds=seconds, details=details, file=file,
                      optimal="length" if shortest else None)

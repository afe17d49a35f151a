"""The backend contract: capabilities, options, the frozen result, and the one public ``solve``.

A backend is any object that satisfies the ``Backend`` protocol (as ``dd._abc`` does for BDD
managers). Callers never call ``Backend._solve`` directly: ``solve`` checks the options and the
capabilities against the problem first (as unified-planning's ``OneshotPlannerMixin.solve``
does), so a backend is only ever handed a problem it declared it can represent.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace
from enum import Enum
from typing import TYPE_CHECKING, Any, Callable, Hashable, Mapping, Protocol, Sequence, runtime_checkable

from adlne.errors import BackendError, OptionError, TimeLimitExceeded, UnsupportedError
from adlne.gr1spec import GR1Spec
from adlne.limits import Deadline, LimitLike

if TYPE_CHECKING:
    from adlne.model import Model


class Status(str, Enum):
    """What a backend concluded."""

    PLAN = "plan"
    NO_PLAN = "no_plan"
    UNKNOWN = "unknown"
    REALIZABLE = "realizable"
    UNREALIZABLE = "unrealizable"
    UNSUPPORTED = "unsupported"
    TIMEOUT = "timeout"
    MEMOUT = "memout"
    ERROR = "error"

    @property
    def solved(self) -> bool | None:
        """True when a plan or strategy exists, False when proven not to, None when undecided."""
        if self in (Status.PLAN, Status.REALIZABLE):
            return True
        if self in (Status.NO_PLAN, Status.UNREALIZABLE):
            return False
        return None


@dataclass(frozen=True)
class Capabilities:
    """What a backend can represent and what it promises."""

    environment: bool = False        # ENV tags, inputs, assumptions, fairness
    nondeterminism: bool = False     # actions with several outcomes
    integers: bool = True            # bounded integer variables
    costs: bool = False              # COST and Penalty are read (a result may then be cost-optimal)
    several_goals: bool = False      # more than one Goal
    parallel_sys_tags: bool = False  # several SYS tags with actions acting in one step
    determinises: bool = False       # plans on the determinisation of spec section 7
    fair_outcomes: bool = False      # EFFECT: fair (docs/fair.md): strong fairness of outcomes

    def as_dict(self) -> dict[str, bool]:
        """Plain dictionary (for ``planners backends`` and JSON)."""
        return dict(self.__dict__)


@dataclass(frozen=True)
class Option:
    """A backend option: its default, a parser from the ``KEY=VALUE`` text, and a help line."""

    default: Any
    parse: Callable[[str], Any] = str
    help: str = ""
    choices: tuple[str, ...] = ()


def parse_bool(text: str) -> bool:
    """``true/false/1/0/yes/no/on/off``."""
    t = text.strip().lower()
    if t in ("1", "true", "yes", "on"):
        return True
    if t in ("0", "false", "no", "off"):
        return False
    raise ValueError(f"expected a Boolean (true, false, yes, no, on, off, 1, 0), not {text!r}")


@dataclass(frozen=True)
class Result:
    """The frozen outcome of one ``solve`` call; its invariants are checked on construction.

    ``optimal`` says what the plan is proven optimal for: ``"length"`` (no plan has fewer
    actions), ``"cost"`` (none is cheaper), or None (a valid plan, nothing more is claimed). It is
    a property of this answer, not of the backend: the same backend with other options (a greedy
    search) gives plans with no such proof.
    """

    status: Status
    backend: str
    plan: tuple[str, ...] | None = None
    length: int | None = None
    cost: int | None = None
    seconds: float = 0.0
    details: Mapping[str, Any] = field(default_factory=dict)
    file: str = ""
    optimal: str | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.status, Status):
            raise TypeError(f"status must be a Status, not {self.status!r}")
        if self.optimal not in OPTIMALITY:
            raise ValueError(f"optimal is one of {OPTIMALITY}, not {self.optimal!r}")
        if self.optimal is not None and self.plan is None:
            raise ValueError("only a plan can be optimal")
        if self.status is Status.PLAN:
            if self.plan is None:
                raise ValueError("status 'plan' needs a plan")
            if self.length != len(self.plan):
                raise ValueError(f"length {self.length} differs from the plan's {len(self.plan)} steps")
        elif self.status is not Status.REALIZABLE and self.plan is not None:
            raise ValueError(f"status {self.status.value!r} cannot carry a plan")
        if self.plan is not None and self.length != len(self.plan):
            raise ValueError("length must equal the number of plan steps")
        if self.plan is None and self.length is not None and self.status is not Status.REALIZABLE:
            raise ValueError("a length without a plan")
        if self.cost is not None and self.cost < 0:
            raise ValueError("cost is never negative")
        if self.seconds < 0 or math.isnan(self.seconds):
            raise ValueError("seconds must be a non-negative number")
        if self.status in (Status.UNSUPPORTED, Status.ERROR, Status.TIMEOUT, Status.MEMOUT) \
                and not self.details.get("reason"):
            raise ValueError(f"status {self.status.value!r} needs a 'reason' in details")

    def to_json(self) -> dict[str, Any]:
        """The ``planners solve --json`` object."""
        return {
            "file": self.file,
            "backend": self.backend,
            "status": self.status.value,
            "plan": list(self.plan) if self.plan is not None else None,
            "length": self.length,
            "cost": self.cost,
            "seconds": round(self.seconds, 6),
            "optimal": self.optimal,
            "details": _jsonable(self.details),
        }

    @classmethod
    def from_json(cls, d: Mapping[str, Any]) -> "Result":
        """A ``Result`` back from its ``to_json`` object (a worker's answer)."""
        plan = tuple(d["plan"]) if d.get("plan") is not None else None
        return cls(Status(d["status"]), d["backend"], plan=plan, length=d.get("length"),
                   cost=d.get("cost"), seconds=float(d.get("seconds") or 0.0),
                   details=dict(d.get("details") or {}), file=d.get("file", ""),
                   optimal=d.get("optimal"))


OPTIMALITY = (None, "length", "cost")


def _jsonable(x: Any) -> Any:
    if isinstance(x, Mapping):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple, set, frozenset)):
        items = sorted(x, key=repr) if isinstance(x, (set, frozenset)) else x
        return [_jsonable(v) for v in items]
    if isinstance(x, Enum):
        return x.value
    if isinstance(x, (str, int, float, bool)) or x is None:
        return x
    return str(x)


@runtime_checkable
class Backend(Protocol):
    """What every backend provides. Implement ``_solve``; call the module function ``solve``."""

    name: str
    description: str
    capabilities: Capabilities
    options: Mapping[str, Option]

    def _solve(self, model: Model, options: Mapping[str, Any], deadline: Deadline) -> Result:
        """Solve a model already checked against the capabilities; options are parsed.

        ``deadline`` is the command's one limit (loading was already under it): check it in every
        loop that can run long (``deadline.check(phase)`` raises ``TimeLimitExceeded``, which
        ``solve`` reports as ``timeout``).
        """
        ...


def parse_options(backend: Backend, raw: Mapping[str, str | Any]) -> dict[str, Any]:
    """Defaults overridden by ``raw``; unknown keys and bad values raise ``OptionError``."""
    out = {k: o.default for k, o in backend.options.items()}
    for key, value in raw.items():
        if key not in backend.options:
            known = ", ".join(sorted(backend.options)) or "none"
            raise OptionError(f"backend {backend.name!r} has no option {key!r} (its options: {known})")
        opt = backend.options[key]
        if isinstance(value, str):
            try:
                value = opt.parse(value)
            except (ValueError, TypeError) as exc:
                raise OptionError(f"option {key}={value!r} of backend {backend.name!r}: "
                                  f"expected {_expected(opt, exc)}") from None
        if opt.choices and value not in opt.choices:
            raise OptionError(f"option {key}={value!r} of backend {backend.name!r}: "
                              f"expected one of {', '.join(opt.choices)}")
        out[key] = value
    return out


def _expected(opt: Option, exc: Exception) -> str:
    """What an option's value must be, in words: its choices, or its kind (and the parser's words)."""
    if opt.choices:
        return "one of " + ", ".join(opt.choices)
    text = str(exc)
    if text.startswith("expected "):  # the parser's own words (ours say what is expected)
        return text[len("expected "):]
    if isinstance(opt.default, bool):
        return "a Boolean (true, false, yes, no, on, off, 1, 0)"
    if isinstance(opt.default, int):
        return "an integer"
    if isinstance(opt.default, float):
        return "a number"
    return f"a valid value ({text})"


def unsupported_reason(caps: Capabilities, model: Model) -> str | None:
    """Why a backend with ``caps`` cannot represent ``model``, or None when it can."""
    if not caps.integers:
        ints = [v.name for v in model.variables if not v.is_bool]
        if ints:
            return f"integer variables are not supported ({ints[0]} at {model.var[ints[0]].pos})"
    if not caps.environment and not caps.determinises:
        if model.env_tags:
            return f"ENV tags are not supported ({model.env_tags[0]})"
        if model.inputs:
            return f"inputs are not supported ({model.inputs[0].name})"
        if model.assumptions or model.fairness:
            return "environment assumptions and fairness are not supported"
    if not caps.nondeterminism and not caps.determinises:
        for a in model.actions:
            if len(a.outcomes) > 1:
                return f"action {a.name} ({a.pos}) has {len(a.outcomes)} outcomes"
    if caps.nondeterminism and not caps.fair_outcomes and model.fair_actions:
        a = model.fair_actions[0]
        return (f"action {a.name} ({a.pos}) has fair outcomes (docs/fair.md); this backend reads "
                "every outcome as the environment's adversarial choice")
    if not caps.several_goals and len(model.goals) > 1:
        return f"{len(model.goals)} Goals; this backend plans to one Goal (spec section 7)"
    if not caps.parallel_sys_tags and len(model.sys_tags) > 1:
        return (f"{len(model.sys_tags)} SYS tags with actions act in parallel "
                f"({', '.join(model.sys_tags)}); this backend plans sequentially")
    if not model.goals:
        return "the problem has no Goal"
    return None


def run_checked(backend: Backend, model: Model | None, options: Mapping[str, Any] | None,
                run: Callable[[dict[str, Any]], Result], file: str = "") -> Result:
    """Parse options, check capabilities, then ``run(options)``, timed, with our errors as results.

    This is the one place that turns our exceptions into results: ``solve`` is this around
    ``Backend._solve``, and a backend's other entries (a replanning call, the Slugs path
    ``SpecBackend.solve_spec`` with ``model=None``) use it too, so every entry refuses and reports
    in the same way. A model with a Goal that no state satisfies is answered here: ``no_plan``
    (``unrealizable`` from a strategy backend, unless Fairness or Assume could make the game
    vacuous; then the backend decides).
    """
    opts = parse_options(backend, options or {})
    file = model.file if model is not None else file
    if model is not None:
        reason = unsupported_reason(backend.capabilities, model)
        if reason is not None:
            return Result(Status.UNSUPPORTED, backend.name, details={"reason": reason}, file=file)
        trivial = _unsatisfiable_goal(backend, model)
        if trivial is not None:
            return trivial
    start = time.perf_counter()
    try:
        result = run(opts)
    except UnsupportedError as exc:
        status, why = Status.UNSUPPORTED, str(exc)
    except TimeLimitExceeded as exc:
        status, why = Status.TIMEOUT, str(exc)
    except BackendError as exc:
        status, why = Status.ERROR, str(exc)
    except MemoryError:
        status, why = Status.MEMOUT, "out of memory"
    else:
        return result if result.file == file else replace(result, file=file)
    return Result(status, backend.name, seconds=time.perf_counter() - start,
                  details={"reason": why}, file=file)


def _unsatisfiable_goal(backend: Backend, model: Model) -> Result | None:
    """The answer when the loader found a Goal that no state satisfies (None: no such Goal)."""
    if not model.unsatisfiable_goals:
        return None
    pos = model.unsatisfiable_goals[0]
    proof = f"no state satisfies the Goal at {pos}"
    if isinstance(backend, StrategyBackend):
        if model.fairness or model.assumptions:
            return None  # the environment's assumptions may be unsatisfiable too: GR(1) decides
        return Result(Status.UNREALIZABLE, backend.name, details={"reason": proof, "proof": proof},
                      file=model.file)
    return Result(Status.NO_PLAN, backend.name, details={"reason": proof, "proof": proof},
                  file=model.file)


def solve(backend: Backend, model: Model, options: Mapping[str, Any] | None = None,
          deadline: LimitLike = None) -> Result:
    """The one public entry: parse options, check capabilities, run, and time the backend.

    ``deadline`` is a ``Deadline`` (the command's own, so that loading counts) or seconds from now.
    """
    limit = Deadline.of(deadline)
    return run_checked(backend, model, options, lambda opts: backend._solve(model, opts, limit))


# ---------------------------------------------------------------------------------------------
# The optional roles (each a runtime-checkable Protocol, as ``dd._abc`` declares a BDD manager).
# ``comparisons``, the command line and the equivalence suite use a backend in a role only when
# ``isinstance(backend, Role)`` holds, and report ``unsupported`` otherwise.


@dataclass(frozen=True)
class Move:
    """One step of a strategy: the action of each ``SYS`` tag (None: idle) and the memory after it."""

    actions: Mapping[str, str | None]
    memory: Hashable


@dataclass(frozen=True)
class AutomatonState:
    """One state of an explicit strategy: the world's values, the actions taken there, the memory."""

    id: int
    values: tuple[tuple[str, int], ...]           # every model variable, in declaration order
    actions: tuple[tuple[str, str | None], ...]   # SYS tag -> action taken from here (None: idle)
    memory: int                                   # the strategy's memory here (gr1: the goal counter)
    successors: tuple[int, ...]                   # ids of the states the environment can move to


@dataclass(frozen=True)
class Automaton:
    """An explicit strategy as a Mealy machine over the model's states (``Strategy.as_automaton``)."""

    variables: tuple[str, ...]
    tags: tuple[str, ...]
    states: tuple[AutomatonState, ...]
    initial: tuple[int, ...]

    def __post_init__(self) -> None:
        n = len(self.states)
        for i, st in enumerate(self.states):
            if st.id != i:
                raise ValueError(f"automaton state {i} has id {st.id}")
            if any(not 0 <= s < n for s in st.successors):
                raise ValueError(f"automaton state {i} has a successor outside 0..{n - 1}")
        if any(not 0 <= s < n for s in self.initial):
            raise ValueError("an initial automaton state is out of range")


@runtime_checkable
class Strategy(Protocol):
    """What a strategy backend's ``synthesize`` returns."""

    realizable: bool

    def winning_states(self, limit: int = 100_000) -> Sequence[Mapping[str, int]]:
        """The model's states (a value for every variable) from which the system wins."""
        ...

    def start(self, state: Mapping[str, int]) -> Hashable:
        """The memory at the start of a run from ``state``."""
        ...

    def step(self, state: Mapping[str, int], memory: Hashable) -> Move | None:
        """The move from ``state`` with ``memory``; None where the strategy has none (outside its region)."""
        ...

    def as_automaton(self, limit: int = 100_000) -> Automaton:
        """The explicit Mealy machine of every state reachable under the strategy (at most ``limit``)."""
        ...


@runtime_checkable
class StrategyBackend(Backend, Protocol):
    """A backend that also synthesizes strategies (the simulation runs them as they are)."""

    def synthesize(self, model: Model, options: Mapping[str, Any] | None = None,
                   deadline: LimitLike = None) -> Strategy:
        """The strategy of ``model`` (``realizable`` False when there is none); options as text or parsed."""
        ...


@runtime_checkable
class SpecBackend(Backend, Protocol):
    """A backend that also solves a GR(1) specification read from Slugs (``planners solve X.slugsin``)."""

    def solve_spec(self, spec: GR1Spec, options: Mapping[str, Any] | None = None,
                   deadline: LimitLike = None, file: str = "") -> Result:
        """Solve ``spec`` directly, through ``run_checked`` (``file`` names it in the result)."""
        ...


@runtime_checkable
class ReplanningBackend(Backend, Protocol):
    """A backend that plans again from a given state, reusing its work (the simulation's interrupts)."""

    def replan(self, model: Model, state: Mapping[str, int], options: Mapping[str, Any] | None = None,
               deadline: LimitLike = None) -> Result:
        """A plan from ``state`` (a value for every variable of ``model``); the statuses of ``solve``."""
        ...


# ---------------------------------------------------------------------------------------------
# Explanations (issue 14): why a specification is unrealizable, why a problem has no plan.


@dataclass(frozen=True)
class Obligation:
    """One element of an explanation: a system obligation (or a Goal conjunct) and where it is written."""

    kind: str          # "Goal", "Guarantee", "Precondition", "SYS_INIT", "SYS_TRANS", "SYS_LIVENESS", "Goal conjunct"
    text: str          # the source text (or the formula) of the obligation
    file: str = ""
    line: int = 0
    column: int = 0
    name: str = ""     # what it belongs to (the action of a precondition), when anything
    source: str = ""   # the source line, as written

    def where(self) -> str:
        """``FILE:LINE:COL``."""
        return f"{self.file}:{self.line}:{self.column}"

    def to_json(self) -> dict[str, Any]:
        """``{"kind", "line", "column", "text"}`` (and ``"name"``, ``"source"`` when known)."""
        out: dict[str, Any] = {"kind": self.kind, "line": self.line, "column": self.column, "text": self.text}
        if self.name:
            out["name"] = self.name
        if self.source:
            out["source"] = self.source
        return out


@dataclass(frozen=True)
class Finding:
    """A warning of the assumption checks (well-separation, vacuity), with the play that shows it."""

    kind: str                      # "well-separation", "vacuous Guarantee", "vacuous Goal", ...
    message: str
    file: str = ""
    line: int = 0
    column: int = 0
    play: tuple[str, ...] = ()     # readable lines

    def to_json(self) -> dict[str, Any]:
        """JSON-ready form."""
        return {"kind": self.kind, "message": self.message, "line": self.line, "column": self.column,
                "play": list(self.play)}


@dataclass(frozen=True)
class Explanation:
    """What ``planners explain`` found: minimal cores, the story of the counter-play, warnings.

    ``status`` is ``unrealizable`` or ``no_plan`` with ``cores`` (each a minimal set of
    obligations whose restriction is still unrealizable / unreachable), ``realizable`` or
    ``plan`` when there is nothing to explain, or ``timeout``/``memout``/``unsupported``/``error``
    with ``details["reason"]``. ``complete`` is False when ``--all`` stopped at its limit.
    """

    status: Status
    file: str = ""
    cores: tuple[tuple[Obligation, ...], ...] = ()
    minimal: bool = True
    complete: bool = True
    checks: int = 0
    seconds: float = 0.0
    story: tuple[str, ...] = ()
    warnings: tuple[Finding, ...] = ()
    details: Mapping[str, Any] = field(default_factory=dict)

    def to_json(self) -> dict[str, Any]:
        """``{"file", "status", "cores", "minimal", "checks", "seconds", ...}``."""
        return {"file": self.file, "status": self.status.value,
                "cores": [[o.to_json() for o in core] for core in self.cores],
                "minimal": self.minimal, "complete": self.complete, "checks": self.checks,
                "seconds": round(self.seconds, 6), "story": list(self.story),
                "warnings": [w.to_json() for w in self.warnings], "details": _jsonable(self.details)}


@runtime_checkable
class ExplainingBackend(Backend, Protocol):
    """A backend that explains an unrealizable game: minimal cores, the counter-play, assumption checks."""

    def explain(self, problem: Any, options: Mapping[str, Any] | None = None, deadline: LimitLike = None,
                cores: int = 1) -> Explanation:
        """Explain ``problem`` (a ``Model`` or a GR(1) specification): up to ``cores`` minimal cores."""
        ...

    def check_assumptions(self, problem: Any, options: Mapping[str, Any] | None = None,
                          deadline: LimitLike = None) -> tuple[Finding, ...]:
        """Well-separation and vacuity warnings of ``problem``."""
        ...

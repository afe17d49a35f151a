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
from typing import Any, Callable, Mapping, Protocol, runtime_checkable

from adlne.errors import BackendError, OptionError, UnsupportedError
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
    costs: bool = False              # COST and Penalty are minimised
    optimal: bool = False            # plans are shortest (or cheapest when ``costs``)
    several_goals: bool = False      # more than one Goal
    parallel_sys_tags: bool = False  # several SYS tags with actions acting in one step
    determinises: bool = False       # plans on the determinisation of spec section 7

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
    raise ValueError(f"expected a Boolean, got {text!r}")


@dataclass(frozen=True)
class Result:
    """The frozen outcome of one ``solve`` call; its invariants are checked on construction."""

    status: Status
    backend: str
    plan: tuple[str, ...] | None = None
    length: int | None = None
    cost: int | None = None
    seconds: float = 0.0
    details: Mapping[str, Any] = field(default_factory=dict)
    file: str = ""

    def __post_init__(self) -> None:
        if not isinstance(self.status, Status):
            raise TypeError(f"status must be a Status, not {self.status!r}")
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
        if self.status in (Status.UNSUPPORTED, Status.ERROR, Status.TIMEOUT) and not self.details.get("reason"):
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
            "details": _jsonable(self.details),
        }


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

    def _solve(self, model: Model, options: Mapping[str, Any], timeout: float | None) -> Result:
        """Solve a model already checked against the capabilities; options are parsed."""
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
                raise OptionError(f"option {key}={value!r} of backend {backend.name!r}: {exc}") from None
        if opt.choices and value not in opt.choices:
            raise OptionError(f"option {key}={value!r} of backend {backend.name!r}: "
                              f"expected one of {', '.join(opt.choices)}")
        out[key] = value
    return out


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
    if not caps.several_goals and len(model.goals) > 1:
        return f"{len(model.goals)} Goals; this backend plans to one Goal (spec section 7)"
    if not caps.parallel_sys_tags and len(model.sys_tags) > 1:
        return (f"{len(model.sys_tags)} SYS tags with actions act in parallel "
                f"({', '.join(model.sys_tags)}); this backend plans sequentially")
    if not model.goals:
        return "the problem has no Goal"
    return None


def run_checked(backend: Backend, model: Model, options: Mapping[str, Any] | None,
                run: Callable[[dict[str, Any]], Result]) -> Result:
    """Parse options, check capabilities, then ``run(options)``, timed, with our errors as results.

    ``solve`` is this around ``Backend._solve``; a backend's other entries (such as a replanning
    call) use it too, so every entry refuses and reports in the same way.
    """
    opts = parse_options(backend, options or {})
    reason = unsupported_reason(backend.capabilities, model)
    if reason is not None:
        return Result(Status.UNSUPPORTED, backend.name, details={"reason": reason}, file=model.file)
    start = time.perf_counter()
    try:
        result = run(opts)
    except UnsupportedError as exc:
        status, why = Status.UNSUPPORTED, str(exc)
    except BackendError as exc:
        status, why = Status.ERROR, str(exc)
    except MemoryError:
        status, why = Status.ERROR, "out of memory"
    else:
        return result if result.file == model.file else replace(result, file=model.file)
    return Result(status, backend.name, seconds=time.perf_counter() - start,
                  details={"reason": why}, file=model.file)


def solve(backend: Backend, model: Model, options: Mapping[str, Any] | None = None,
          timeout: float | None = None) -> Result:
    """The one public entry: parse options, check capabilities, run, and time the backend."""
    return run_checked(backend, model, options, lambda opts: backend._solve(model, opts, timeout))

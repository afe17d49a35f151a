"""The GR(1) specification object: what the ADLnE translation and the Slugs readers produce.

The six parts follow Slugs' headers. Formulas are ``adlne.expr`` trees over current and next
values (``Var(name, primed=True)`` is the next value). Turn model (Mealy, as Slugs): from the
current state the environment picks next inputs satisfying ``env_trans``, then the system picks
next outputs satisfying ``sys_trans`` having seen them. Liveness formulas may mention current
and next values, as in Slugs.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from .expr import Formula
from .pos import NOWHERE, Pos


@dataclass(frozen=True)
class GR1Variable:
    """An input or output with its domain ``lo..hi`` (Booleans are ``0..1`` with ``is_bool``)."""

    name: str
    lo: int = 0
    hi: int = 1
    is_bool: bool = True

    def __post_init__(self) -> None:
        assert self.lo <= self.hi, f"empty domain for {self.name}"


@dataclass(frozen=True)
class Part:
    """One formula of a part, with a readable origin (which law or source line made it)."""

    formula: Formula
    origin: str = ""
    pos: Pos = field(default=NOWHERE, compare=False, repr=False)


@dataclass(frozen=True)
class GR1Spec:
    """A GR(1) game: inputs (environment) and outputs (system) and the six formula parts."""

    inputs: tuple[GR1Variable, ...]
    outputs: tuple[GR1Variable, ...]
    env_init: tuple[Part, ...] = ()
    sys_init: tuple[Part, ...] = ()
    env_trans: tuple[Part, ...] = ()
    sys_trans: tuple[Part, ...] = ()
    env_liveness: tuple[Part, ...] = ()
    sys_liveness: tuple[Part, ...] = ()
    name: str = ""
    # For specs translated from ADLnE: output variable -> {action number: action name}.
    action_names: tuple[tuple[str, tuple[tuple[int, str], ...]], ...] = ()
    # Fair outcomes (docs/fair.md): each formula, over current and next values, is one group of
    # environment moves (``act_TAG = a & outcome k of a``) that strong fairness grants.
    fair_outcomes: tuple[Part, ...] = ()

    def __post_init__(self) -> None:
        names = [v.name for v in self.inputs + self.outputs]
        assert len(names) == len(set(names)), "input and output names are unique"

    @property
    def variables(self) -> tuple[GR1Variable, ...]:
        """Inputs then outputs."""
        return self.inputs + self.outputs

    def variable(self, name: str) -> GR1Variable:
        """Look a variable up by name."""
        for v in self.variables:
            if v.name == name:
                return v
        raise KeyError(name)

    def action_name(self, output: str, value: int) -> str | None:
        """The ADLnE action that value ``value`` of action variable ``output`` stands for."""
        for out, table in self.action_names:
            if out == output:
                return dict(table).get(value)
        return None

"""Which conditions of Corollary 3.1.2 (thesis section 3.1; spec section 7) a model meets.

When all hold, the game of spec section 6 and the classical problem of section 7 are the same
problem. Each check names the first place (in file order) that breaks it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Iterable

from .pos import NOWHERE, Pos

if TYPE_CHECKING:
    from .model import Model


@dataclass(frozen=True)
class ConditionCheck:
    """One condition: whether it holds and, when not, why and where it first breaks."""

    name: str
    holds: bool
    detail: str
    pos: Pos = field(default=NOWHERE, compare=False)

    @property
    def source_line(self) -> str:
        """The source line of ``pos`` (empty when unknown)."""
        return source_line(self.pos)


def source_line(pos: Pos) -> str:
    """The text of the line ``pos`` points at, without its line end (empty when unreadable)."""
    if pos.line <= 0:
        return ""
    try:
        lines = Path(pos.file).read_text(encoding="utf-8").splitlines()
    except (OSError, UnicodeDecodeError):
        return ""
    return lines[pos.line - 1].rstrip() if pos.line <= len(lines) else ""


def _first(found: Iterable[tuple[Pos, str]]) -> tuple[Pos, str] | None:
    """The breaking place earliest in the file; generated places (no line) come last."""
    items = list(found)
    if not items:
        return None
    return min(items, key=lambda it: (it[0].line <= 0, it[0].line, it[0].col))


def _check(name: str, ok_detail: str, found: list[tuple[Pos, str]]) -> ConditionCheck:
    first = _first(found)
    if first is None:
        return ConditionCheck(name, True, ok_detail)
    pos, what = first
    more = f" ({len(found)} places in all)" if len(found) > 1 else ""
    where = f"{pos}: " if pos.line > 0 else ""
    return ConditionCheck(name, False, f"{where}{what}{more}", pos)


def corollary_conditions(model: Model) -> tuple[ConditionCheck, ...]:
    """Every Corollary 3.1.2 condition, plus ours: at most one ``SYS`` tag with actions."""
    env = [(a.pos, f"action {a.name} has tag {a.tag}, not SYS")
           for a in model.actions if not a.is_sys]
    multi_pre = [((a.precondition[1].pos if a.precondition[1].pos != NOWHERE else a.pos),
                  f"action {a.name} has {len(a.precondition)} precondition clauses")
                 for a in model.actions if len(a.precondition) > 1]
    multi_eff = [((a.outcomes[1].pos if a.outcomes[1].pos != NOWHERE else a.pos),
                  f"action {a.name} has {len(a.outcomes)} outcomes")
                 for a in model.actions if len(a.outcomes) > 1]
    inputs = [(v.pos, f"input {v.name} is a free environment input") for v in model.inputs]
    assumes = [(c.pos, f"{c.origin or 'Assume'} constrains the environment")
               for c in model.assumptions]
    fair = [(c.pos, "Fairness assumes an environment that moves") for c in model.fairness]
    sys_tags = model.sys_tags
    extra_tags = [(model.actions_of(t)[0].pos,
                   f"tag {t} acts in parallel with {sys_tags[0]}") for t in sys_tags[1:]]
    return (
        _check("every action is SYS", "all actions have a SYS tag (no ENV tags)", env),
        _check("every precondition is a single clause",
               "no precondition has more than one clause", multi_pre),
        _check("every effect is a single clause", "every action has exactly one outcome",
               multi_eff),
        _check("no inputs", "no input variables", inputs),
        _check("no Assume", "no Assume", assumes),
        _check("no Fairness", "no Fairness", fair),
        _check("at most one SYS tag with actions",
               f"{len(sys_tags)} SYS tag with actions" if sys_tags else "no SYS actions",
               extra_tags),
    )


def is_deterministic_problem(model: Model) -> bool:
    """True when every condition holds: the game and the classical problem coincide."""
    return all(c.holds for c in corollary_conditions(model))

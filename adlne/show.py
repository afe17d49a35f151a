"""Readable text of a loaded model: variables, each tag's action numbering, and the conditions."""

from __future__ import annotations

from .expr import TRUE, to_text
from .model import Model, is_sys_tag


def describe(model: Model) -> str:
    """The text ``planners show FILE`` prints."""
    lines: list[str] = [f"domain {model.domain}  ({model.file})"]
    if model.constants:
        lines.append("constants: " + ", ".join(f"{k} = {v}" for k, v in model.constants))
    lines.append("")
    lines.append(f"variables ({len(model.variables)}):")
    width = max((len(v.name) for v in model.variables), default=0)
    for v in model.variables:
        writer = model.writer.get(v.name)
        role = f"written by {writer}" if writer else ("free input" if v.kind.value == "input" else "inertial")
        lines.append(f"  {v.kind.value:5} {v.name:<{width}}  {v.type_text():<8}  {role}")
    for tag in model.tags:
        acts = model.actions_of(tag)
        kind = "system" if is_sys_tag(tag) else "environment"
        lines.append("")
        head = f"tag {tag} ({kind}, {len(acts)} actions"
        head += ", 0 = idle)" if is_sys_tag(tag) else ", no idle action)"
        lines.append(head + ":")
        for a in acts:
            pre = " | ".join("{" + to_text(c.formula) + "}" for c in a.precondition)
            lines.append(f"  {a.number:>3}  {a.name}")
            lines.append(f"       PRECOND: {pre}")
            if a.domain_guard != TRUE:
                lines.append(f"       PRE* adds: {to_text(a.domain_guard)}")
            for k, o in enumerate(a.outcomes, 1):
                label = "EFFECT: " if len(a.outcomes) == 1 else f"{'fair ' if a.fair else ''}outcome {k}:"
                lines.append(f"       {label} {to_text(o.formula)}")
            if to_text(a.cost) != "1":
                lines.append(f"       COST: {to_text(a.cost)}")
    sections = [
        ("Init", [model.init] if model.init != TRUE else []),
        ("Guarantee", [c.formula for c in model.guarantees]),
        ("Assume", [c.formula for c in model.assumptions]),
        ("Goal", [c.formula for c in model.goals]),
        ("Fairness", [c.formula for c in model.fairness]),
    ]
    for title, formulas in sections:
        if formulas:
            lines.append("")
            for f in formulas:
                lines.append(f"{title}: {to_text(f)}")
    for c in model.guarantees:
        if c.origin != "Guarantee":
            lines.append(f"  (from {c.origin})")
    for p in model.penalties:
        lines.append(f"Penalty {p.weight}: {to_text(p.formula)}")
    if model.agents:
        lines.append("")
        for ag in model.agents:
            lines.append(f"agent {ag.name} = ({ag.x}, {ag.y})")
    return "\n".join(lines)

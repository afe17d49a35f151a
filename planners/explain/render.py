"""An ``Explanation`` as text for the terminal (its JSON is ``Explanation.to_json``)."""

from __future__ import annotations

from typing import Callable, Sequence

from planners.base import Explanation, Finding, Obligation, Status


def _plural(n: int, word: str) -> str:
    return f"{n} {word}" + ("" if n == 1 else "s")


def element_lines(o: Obligation, indent: str = "  ", source: bool = True) -> list[str]:
    """``FILE:LINE:COL  KIND  TEXT`` and, when it says more (and ``source``), the source line."""
    what = f"{o.kind} of {o.name}" if o.kind == "Precondition" else \
        f"{o.kind} '{o.name}'" if o.name and o.line <= 0 else o.kind
    lines = [f"{indent}{o.where()}  {what}: {o.text}"]
    if source and o.source and o.source.replace(" ", "") != o.text.replace(" ", ""):
        lines.append(f"{indent}    | {o.source}")
    return lines


def cores_lines(cores: Sequence[Sequence[Obligation]], heading: Callable[[int, Sequence[Obligation]], str],
                source: bool = True) -> list[str]:
    """Every core's obligations, each core under ``heading(k, core)`` when there are several."""
    lines: list[str] = []
    for k, core in enumerate(cores, 1):
        if len(cores) > 1:
            lines.append(heading(k, core))
        for o in core:
            lines += element_lines(o, source=source)
    return lines


def finding_lines(f: Finding) -> list[str]:
    """A warning of the assumption checks, compiler style, with its play."""
    where = f"{f.file}:{f.line}:{f.column}: " if f.file else ""
    return [f"{where}warning: {f.message}"] + [f"    {x}" for x in f.play]


def render(e: Explanation) -> str:
    """The whole explanation as text."""
    lines: list[str] = []
    secs = f"{e.seconds:.2f} s"
    if e.status is Status.UNREALIZABLE:
        n = len(e.cores)
        count = "a minimal unrealizable core" if n == 1 and e.complete else \
            f"{_plural(n, 'minimal unrealizable core')}" + ("" if e.complete else " (the limit; there may be more)")
        lines.append(f"{e.file}: unrealizable; {count} ({_plural(e.checks, 'fixpoint check')}, {secs})")
        lines += cores_lines(e.cores, lambda k, core: f"core {k} ({_plural(len(core), 'obligation')}):")
        lines.append("The game restricted to " + ("these obligations" if n == 1 else "the obligations of a core")
                     + ", with every assumption of the environment kept, is unrealizable; without any one "
                       "of them it is realizable.")
    elif e.status is Status.NO_PLAN:
        n = len(e.cores)
        lines.append(f"{e.file}: no plan; {_plural(n, 'minimal set')} of Goal conjuncts that no reachable "
                     f"state satisfies together ({secs})")
        lines += cores_lines(e.cores, lambda k, _core: f"set {k}:")
    elif e.status is Status.REALIZABLE:
        lines.append(f"{e.file}: realizable: there is nothing to explain ({secs})")
    elif e.status is Status.PLAN:
        lines.append(f"{e.file}: a plan exists: there is nothing to explain ({secs})")
    else:
        lines.append(f"{e.file}: {e.status.value}: {e.details.get('reason', '')}")
    lines += list(e.story)
    if e.details.get("classical_reading") and e.status is Status.NO_PLAN:
        lines.append("(classical reading: " + "; ".join(e.details["classical_reading"]) + ")")
    if e.warnings:
        lines.append("Assumption checks:")
        for f in e.warnings:
            lines += ["  " + x for x in finding_lines(f)]
    elif "assumption_checks" in e.details:
        lines.append(f"Assumption checks: {e.details['assumption_checks']}")
    return "\n".join(lines)

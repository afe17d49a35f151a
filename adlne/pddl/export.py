"""``planners export FILE --to pddl -o DIR``: the classical reading of a model as STRIPS PDDL.

The model is grounded by ``adlne.grounding.ground`` (spec section 7: SYS actions only, first
outcome or all-outcomes determinisation, integers as atoms ``x=k``) and written by
``adlne.grounding.pddl.to_pddl``; this module only places the files and maps the plans that
Fast Downward or pyperplan find back to the model's action names, so our validator can check
them.
"""

from __future__ import annotations

import re
from pathlib import Path

from ..errors import PlannersError
from ..grounding import GroundTask, ground
from ..grounding.pddl import pddl_names, to_pddl
from ..model import Model

_STEP = re.compile(r"^\s*\(\s*([^\s()]+)[^)]*\)")


def export_pddl(model: Model, out_dir: str | Path, determinisation: str = "first",
                costs: bool = False) -> tuple[Path, Path]:
    """Write ``domain.pddl`` and ``problem.pddl`` into ``out_dir``; returns their paths."""
    domain_text, problem_text = export_texts(model, determinisation, costs)[:2]
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    dpath, ppath = out / "domain.pddl", out / "problem.pddl"
    dpath.write_text(domain_text, encoding="utf-8")
    ppath.write_text(problem_text, encoding="utf-8")
    return dpath, ppath


def export_texts(model: Model, determinisation: str = "first",
                 costs: bool = False) -> tuple[str, str, GroundTask]:
    """The STRIPS domain and problem texts and the grounded task they were written from."""
    task = ground(model, determinisation)
    domain_text, problem_text = to_pddl(task, costs=costs)
    return domain_text, problem_text, task


def plan_from_pddl(task: GroundTask, plan_text: str) -> tuple[str, ...]:
    """A plan of the exported task (``(op)`` per line, as FD and pyperplan write) as model actions."""
    _, op_names = pddl_names(task)
    by_name = {n: op.action for n, op in zip(op_names, task.operators)}
    steps: list[str] = []
    for number, line in enumerate(plan_text.splitlines(), start=1):
        if not line.strip() or line.lstrip().startswith(";"):
            continue
        m = _STEP.match(line)
        if m is None or m.group(1).lower() not in by_name:
            raise PlannersError(f"plan line {number}: {line.strip()!r} is not an operator of the exported task")
        steps.append(by_name[m.group(1).lower()])
    return tuple(steps)

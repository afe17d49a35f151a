"""``planners validate DOMAIN PROBLEM PLAN``: VAL's verdict on an IPC plan file, with the reason.

    planners validate domain.pddl p01.pddl sas_plan
    planners validate p01.pddl sas_plan            # the domain found beside the problem

Prints ``Plan valid: N steps, cost C (unit cost|general cost)`` and exits 0, or
``Plan invalid: step K (action args): precondition (atom) is false`` (or the goal that is not
reached) and exits 1; an input that cannot be read exits 33 (``planners.exitcodes``). The
judge is ``adlne.pddl.validate``, independent of the grounder and of every backend.
"""

from __future__ import annotations

import json
import sys
from typing import Callable, TypeVar

import click

from adlne.errors import LoadError, PlannersError

from .exitcodes import ExitCode

T = TypeVar("T")


def judge(files: tuple[str, ...], third: str, command: str, check: Callable[[str, str, str], T]) -> T:
    """``check(DOMAIN, PROBLEM, THIRD)`` (the domain found beside the problem when left out); an
    input that cannot be read is its message and exit 33, never a traceback."""
    from adlne.pddl.discover import find_domain

    try:
        if len(files) == 2:
            domain = find_domain(files[0])
            if domain is None:
                raise PlannersError(f"{files[0]}: no domain file found beside it "
                                    f"(name it: planners {command} DOMAIN PROBLEM {third})")
            files = (str(domain),) + files
        if len(files) != 3:
            raise PlannersError(f"expected DOMAIN PROBLEM {third} (or PROBLEM {third})")
        return check(*files)
    except LoadError as exc:
        for d in exc.diagnostics:
            click.echo(d.format(), err=True)
        sys.exit(int(ExitCode.INPUT_ERROR))
    except PlannersError as exc:
        click.echo(f"planners: {exc}", err=True)
        sys.exit(int(ExitCode.INPUT_ERROR))


@click.command("validate")
@click.argument("files", nargs=-1, required=True)
@click.option("--json", "as_json", is_flag=True, help="The verdict as one JSON object.")
def validate_command(files: tuple[str, ...], as_json: bool) -> None:
    """Validate a PLAN against a PDDL DOMAIN and PROBLEM (DOMAIN may be left out)."""
    from adlne.pddl.validate import validate_files

    verdict = judge(files, "PLAN", "validate", lambda dom, prob, plan: validate_files(dom, prob, plan))
    if as_json:
        click.echo(json.dumps({"valid": verdict.valid, "steps": verdict.steps, "cost": verdict.cost,
                               "failed_step": verdict.failed_step, "reason": verdict.reason,
                               "unit_cost": verdict.unit_cost}))
    else:
        click.echo(verdict.text())
    sys.exit(0 if verdict.valid else 1)

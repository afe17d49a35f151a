"""``planners validate-policy DOMAIN PROBLEM POLICY``: the independent judge's verdict on a FOND policy.

    planners validate-policy domain.pddl p01.pddl policy.txt
    planners validate-policy p01.pddl policy.json --solution strong

The policy is a file ``planners solve --policy`` writes (PRP-style text, or ``planners-policy``
JSON by its ``.json`` extension; rules over partial or full states); the kind (strong-cyclic or strong) is the one the file states
unless ``--solution`` says otherwise. Prints ``Policy valid (...)`` and exits 0, or ``Policy
invalid (...): why, in the state {atoms}`` and exits 1; an input that cannot be read exits 33.
The judge is ``planners.policy_check``, on the reference semantics, not on any solver's code.
"""

from __future__ import annotations

import json
import sys
from typing import Any

import click

from .validate import judge


@click.command("validate-policy")
@click.argument("files", nargs=-1, required=True)
@click.option("--solution", type=click.Choice(["strong-cyclic", "strong"]), default=None,
              help="the kind of policy to check for [default: what the file says]")
@click.option("--json", "as_json", is_flag=True, help="The verdict as one JSON object.")
def validate_policy_command(files: tuple[str, ...], solution: str | None, as_json: bool) -> None:
    """Check that a POLICY solves a FOND PDDL DOMAIN and PROBLEM (DOMAIN may be left out)."""
    from adlne.pddl import load_pddl

    from .policy_check import check_policy, read_policy_file

    def check(domain: str, problem: str, policy: str) -> Any:
        model = load_pddl(domain, problem)
        rules, kind = read_policy_file(policy, model)
        return check_policy(model, rules, solution or kind)

    verdict = judge(files, "POLICY", "validate-policy", check)
    if as_json:
        click.echo(json.dumps({"valid": verdict.valid, "solution": verdict.solution, "states": verdict.states,
                               "goal_states": verdict.goal_states, "reason": verdict.reason,
                               "state": list(verdict.failing_state) if verdict.failing_state else None}))
    else:
        click.echo(verdict.text())
    sys.exit(0 if verdict.valid else 1)

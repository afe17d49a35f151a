"""The ``planners explain`` command (registered in the entry-point group ``planners.commands``)."""

from __future__ import annotations

import json
import sys
from typing import Mapping

import click

from adlne.errors import PlannersError, TimeLimitExceeded
from adlne.limits import Deadline
from planners.base import Explanation, Status
from planners.cli import error_code, error_record
from planners.exitcodes import ExitCode, of_status


@click.command("explain")
@click.argument("files", nargs=-1, required=True)
@click.option("-D", "defines", multiple=True, metavar="NAME=INT",
              help="Override a `const` of the file (repeatable), e.g. -D FAIR=0.")
@click.option("--all", "all_cores", is_flag=True,
              help="Every minimal unrealizable core (MARCO), up to --max-cores.")
@click.option("--max-cores", type=click.IntRange(min=1), default=20, show_default=True,
              help="How many cores --all lists at most.")
@click.option("-b", "--backend", "backend", default=None,
              help="The backend that explains games (default: the first installed one that can).")
@click.option("--opt", "opts", multiple=True, metavar="KEY=VALUE", help="Backend option (repeatable).")
@click.option("--timeout", type=click.FloatRange(min=0), default=None,
              help="Time limit in seconds for the whole command.")
@click.option("--no-checks", is_flag=True, help="Skip the well-separation and vacuity checks.")
@click.option("--json", "as_json", is_flag=True, help="One JSON object per problem.")
def explain_command(files: tuple[str, ...], defines: tuple[str, ...], all_cores: bool, max_cores: int,
                    backend: str | None, opts: tuple[str, ...], timeout: float | None, no_checks: bool,
                    as_json: bool) -> None:
    """Explain why FILE has no strategy (a minimal unrealizable core and the environment's winning
    play) or no plan (minimal sets of Goal conjuncts that no reachable state satisfies together).

    \b
    A core lists system obligations (Goal, Guarantee, the precondition of an action, and for
    Slugs files each SYS_INIT / SYS_TRANS / SYS_LIVENESS line) as FILE:LINE:COL: restricted to
    them, with every environment assumption kept, the game is unrealizable; without any one of
    them it is realizable. The story is the environment's shortest winning play, told in the
    file's terms, and the system's dilemma. Problems with an environment also get the
    well-separation and vacuity warnings.
    --json keys: file, status, cores ([{kind, line, column, text, name?, source?}]), minimal,
    complete, checks (fixpoint checks; for no_plan, the reachable states explored), seconds,
    story, warnings, details.
    Exit status: 0 nothing to explain (realizable / a plan exists), 11 explained (unrealizable /
    no plan), 12 unknown, 22 memory, 23 time limit, 32 backend error, 33 input error, 34 unsupported.
    """
    from planners.cli import command_started
    from planners.inputs import group_files, parse_defines, parse_opts

    deadline = Deadline(timeout, start=command_started())
    try:
        defs = parse_defines(defines)
        options = parse_opts(opts)
        codes = [_explain_input(group, defs, deadline, max_cores if all_cores else 1, backend, options,
                                not no_checks, as_json) for group in group_files(list(files))]
    except PlannersError as exc:           # a bad -D or --opt, an unknown backend or option
        click.echo(f"planners: {exc}", err=True)
        sys.exit(int(ExitCode.INPUT_ERROR))
    sys.exit(int(max(codes, default=ExitCode.SUCCESS)))


def _explain_input(group: tuple[str, ...], defines: Mapping[str, int], deadline: Deadline, cores: int,
                   backend: str | None, options: Mapping[str, str], checks: bool, as_json: bool) -> ExitCode:
    """Load and explain one input under the command's ``deadline``, print it; its exit code.

    A file that cannot be read is reported (``FILE:LINE:COL``) and the other inputs go on.
    """
    from planners.inputs import load_problem

    from .render import render
    from .route import explain

    try:
        problem = load_problem(group, defines, deadline=deadline)
    except TimeLimitExceeded as exc:
        result = Explanation(Status.TIMEOUT, group[-1], details={"reason": str(exc)})
    except PlannersError as exc:          # unreadable: its diagnostics (with --json, also its record)
        if as_json:
            click.echo(json.dumps(error_record(group, exc)))
        return ExitCode(error_code(exc))
    else:
        result = explain(problem, deadline, cores, backend, options, checks=checks)
    click.echo(json.dumps(result.to_json()) if as_json else render(result))
    return of_status(result.status)

"""``planners verify FILE CONTROLLER``: check an exported controller against its specification.

The checker (``verify``) uses the reference semantics only, never the solver: a controller that
passes answers every input the assumptions allow from every state it reaches, keeps every
guarantee, and visits every ``Goal`` on every fair cycle. A failure prints a counterexample play.
"""

from __future__ import annotations

import json
from functools import partial
from pathlib import Path
from typing import Any, Sequence

import click

from adlne.errors import OptionError, UnsupportedError
from adlne.limits import Deadline
from adlne.model import Model
from planners.exitcodes import ExitCode

from .cli_common import load_model, run_command
from .verify import DEFAULT_MAX_STATES, Explorable, Report, TableExplorer, policy_explorer, report_text

REJECTED = 1


def explorer_of(path: str, model: Model) -> tuple[Explorable, str]:
    """The checker's view of a controller or policy file made for ``model``, and its kind."""
    from .fileformat import FORMAT, check_against, explicit_table, read_document, read_signature
    from .policy import POLICY_FORMAT, read_policy

    doc, text = read_document(path, (FORMAT, POLICY_FORMAT))
    if doc["format"] == POLICY_FORMAT:
        _m, table = read_policy(path, model, (doc, text))
        return policy_explorer(model, table), "policy"
    kind = doc.get("kind")
    check_against(model, read_signature(doc, path, text), path)
    if kind == "explicit":
        return TableExplorer(explicit_table(doc, path, text)), kind
    if kind == "symbolic":
        from .symbolic import load_symbolic_controller
        from .verify import symbolic_explorer

        return symbolic_explorer(load_symbolic_controller(doc, path, text, model).strategy), kind
    raise UnsupportedError(f"{path}: a {kind} controller replans at run time: it has no fixed answers to "
                           f"check (verify checks explicit, symbolic and policy controllers)")


def report_json(report: Report, kind: str) -> dict[str, Any]:
    """The report as JSON (``--json``)."""
    def play(p: Any) -> dict[str, Any]:
        return {"states": [dict(s) for s in p.states], "actions": list(p.actions), "memory": list(p.memories),
                "loop_start": p.loop_start, "next_state": dict(p.next_state) if p.next_state else None,
                "ending": p.ending}

    return {"verified": report.ok, "kind": kind, "complete": report.complete, "states": report.nodes,
            "transitions": report.transitions, "initial_states": report.initial, "counts": dict(report.counts),
            "seconds": round(report.seconds, 3),
            "failures": [{"kind": f.kind, "message": f.message, "play": play(f.play)} for f in report.failures]}


@click.command("verify")
@click.argument("files", nargs=-1, required=True)
@click.option("-D", "defines", multiple=True, metavar="NAME=INT", help="Override a `const` of the problem.")
@click.option("--max-states", type=int, default=DEFAULT_MAX_STATES, show_default=True,
              help="Stop exploring after this many states of the product (the verdict is then incomplete).")
@click.option("--timeout", type=float, default=None, help="Time limit in seconds for the whole command.")
@click.option("--memory", default=None, metavar="SIZE", help="Memory limit for the whole command, e.g. 2G.")
@click.option("--json", "as_json", is_flag=True, help="Print the report as one JSON object.")
def verify_command(files: tuple[str, ...], defines: tuple[str, ...], max_states: int, timeout: float | None,
                   memory: str | None, as_json: bool) -> None:
    """Model-check CONTROLLER (the last argument) against the problem FILE (ADLnE, or PDDL domain and problem).

    \b
    planners verify examples/tgrid.adl tgrid.json
    Checked on the reference semantics, independently of the solver: every state Init allows
    is answered; in every reachable state every input the assumptions allow is answered, the
    actions are enabled and every Guarantee holds on every transition; and every cycle on which
    every Fairness holds visits every Goal (SCC analysis). A failure prints a counterexample play.
    Exit codes: 0 verified, 1 rejected, 12 incomplete (--max-states reached), 23 time limit,
    22 memory limit, 33 bad input, 34 a controller kind that cannot be checked (replanning).
    """
    run_command(partial(verify_files, files=files, defines=defines, max_states=max_states, as_json=as_json),
                timeout, memory)


def verify_files(deadline: Deadline, files: Sequence[str], defines: Sequence[str], max_states: int,
                 as_json: bool) -> int:
    """The body of ``planners verify`` (run in the command's worker): load both files, check, report."""
    from .verify import verify

    if len(files) < 2:
        raise OptionError("verify takes the problem and the controller: planners verify FILE CONTROLLER")
    *problem, controller = files
    if max_states < 1:
        raise OptionError("--max-states must be at least 1")
    model, _source, _defs = load_model(problem, defines, deadline)
    if not Path(controller).is_file():
        raise OptionError(f"{controller}: no such file")
    ctl, kind = explorer_of(controller, model)
    report = verify(model, ctl, deadline, max_states)
    if as_json:
        click.echo(json.dumps(report_json(report, kind)))
    else:
        click.echo(f"{controller} ({kind} controller) against {model.file}")
        click.echo(report_text(report))
    if not report.complete:
        return int(ExitCode.INCOMPLETE)
    return int(ExitCode.SUCCESS) if report.ok else REJECTED

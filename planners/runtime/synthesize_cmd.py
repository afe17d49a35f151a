"""``planners synthesize FILE -o controller.json``: a controller a robot program can load and step.

``--to json`` (the default; also chosen by ``-o X.json``) writes the explicit Mealy machine with
the ADLnE names (docs/controllers.md); ``--to python`` (``-o X.py``) one module with the same
``step``/``reset`` and nothing outside the standard library; ``--to dot`` (``-o X.dot``) Graphviz;
``--to symbolic`` the strategy's BDDs in ``dd``'s dump format beside a controller file holding
the variable map, for controllers too large to list. A classical backend (``--backend goap``)
gives a ``replanning`` controller file: the planner runs again at run time when the world
interrupts its plan.
"""

from __future__ import annotations

import time
from functools import partial
from pathlib import Path
from typing import Any, Sequence

import click

from adlne.errors import OptionError, UnsupportedError
from adlne.limits import Deadline
from planners.base import Status, StrategyBackend, solve
from planners.exitcodes import ExitCode, of_status

from .cli_common import load_model, run_command

TARGETS = ("json", "python", "dot", "symbolic")
SUFFIXES = {".py": "python", ".dot": "dot", ".gv": "dot", ".json": "json"}


def _target(to: str | None, output: str | None) -> str:
    if to is not None:
        return to
    if output and Path(output).suffix in SUFFIXES:
        return SUFFIXES[Path(output).suffix]
    return "json"


@click.command("synthesize")
@click.argument("files", nargs=-1, required=True)
@click.option("-D", "defines", multiple=True, metavar="NAME=INT", help="Override a `const` of the file.")
@click.option("-b", "--backend", "backend_name", default="gr1", show_default=True,
              help="A strategy backend (gr1) or a classical one (goap, sat: a replanning controller).")
@click.option("--opt", "opts", multiple=True, metavar="KEY=VALUE", help="Backend option (repeatable).")
@click.option("-o", "--output", default=None, help="Output file (json and dot: stdout when absent).")
@click.option("--to", "to", type=click.Choice(TARGETS), default=None,
              help="json (explicit Mealy machine), python (standalone module), dot, or symbolic (BDDs); "
                   "default: from the suffix of -o, else json.")
@click.option("--max-states", type=int, default=100_000, show_default=True,
              help="Largest explicit controller (json, python, dot); beyond it use --to symbolic.")
@click.option("--timeout", type=float, default=None, help="Time limit in seconds for the whole command.")
@click.option("--memory", default=None, metavar="SIZE", help="Memory limit for the whole command, e.g. 2G.")
def synthesize_command(files: tuple[str, ...], defines: tuple[str, ...], backend_name: str,
                       opts: tuple[str, ...], output: str | None, to: str | None, max_states: int,
                       timeout: float | None, memory: str | None) -> None:
    """Synthesize a controller for FILE (ADLnE, or a PDDL domain and problem) and write it.

    \b
    planners synthesize examples/tgrid.adl -o tgrid.json          # explicit controller
    planners synthesize examples/tgrid.adl -o tgrid.py            # standalone Python module
    planners synthesize examples/tgrid.adl --to dot -o tgrid.dot
    planners synthesize examples/switching/case9.adl --to symbolic -o case9.json
    planners synthesize examples/vault.adl --backend goap -o vault-goap.json
    Load any of them with planners.runtime.load_controller (the .py: import it).
    Exit codes: 0 written, 11 unrealizable (the environment's winning play is printed),
    23 time limit, 22 memory limit, 33 bad input, 34 unsupported (e.g. too many states).
    """
    run_command(partial(synthesize, files=files, defines=defines, backend_name=backend_name, opts=opts,
                        output=output, to=to, max_states=max_states), timeout, memory)


def synthesize(deadline: Deadline, files: Sequence[str], defines: Sequence[str], backend_name: str,
               opts: Sequence[str], output: str | None, to: str | None, max_states: int) -> int:
    """The body of ``planners synthesize`` (run in the command's worker): synthesize, then write."""
    from planners.inputs import parse_opts
    from planners.registry import get

    from .fileformat import problem_block

    target = _target(to, output)
    if target in ("python", "symbolic") and not output:
        raise OptionError(f"--to {target} needs -o FILE")
    if max_states < 1:
        raise OptionError("--max-states must be at least 1")
    options = parse_opts(opts)
    backend = get(backend_name)
    model, source, defs = load_model(files, defines, deadline)
    problem = problem_block(model, source, defs or {}, converted=defs is None)
    if not isinstance(backend, StrategyBackend):
        return _replanning(backend, model, problem, options, output, target, deadline)
    start = time.perf_counter()
    strategy = backend.synthesize(model, options, deadline)
    seconds = time.perf_counter() - start
    if not strategy.realizable:
        witness = getattr(strategy, "witness", None)
        click.echo(f"{model.file}: unrealizable: there is no controller", err=True)
        if witness is not None and hasattr(witness, "text"):
            click.echo("  " + witness.text().replace("\n", "\n  "), err=True)
        return int(ExitCode.UNSOLVABLE)
    synthesis = {"backend": backend.name, "options": dict(options), "seconds": round(seconds, 3)}
    return _write(strategy, model, problem, synthesis, output, target, max_states)


def _write(strategy: Any, model: Any, problem: dict[str, Any], synthesis: dict[str, Any], output: str | None,
           target: str, max_states: int) -> int:
    if target == "symbolic":
        from .symbolic import write_symbolic

        if not hasattr(strategy, "moves"):
            raise UnsupportedError(f"backend {synthesis['backend']} has no symbolic strategy to save")
        bdd = write_symbolic(output, strategy, model, problem, synthesis)  # type: ignore[arg-type]
        click.echo(f"wrote {output} and {bdd}: symbolic controller for {model.file} "
                   f"(synthesized by {synthesis['backend']} in {synthesis['seconds']} s)")
        return int(ExitCode.SUCCESS)
    from .explicit import explicit_header, table_of

    table = table_of(strategy, model, max_states)
    if target == "json":
        from .fileformat import explicit_text

        text = explicit_text(explicit_header(model, problem, synthesis), table)
    elif target == "python":
        from .pyexport import module_source

        text = module_source(table, model, problem, synthesis)
    else:
        from .dot import to_dot

        text = to_dot(table, model.domain)
    kind = {"json": "explicit controller", "python": "standalone Python controller",
            "dot": "Graphviz DOT of the controller"}[target]
    return _emit(text, output, f"{kind} for {model.file}: {len(table['values'])} states, "
                 f"{len(table['initial'])} initial, SYS tags {', '.join(table['tags']) or 'none'} "
                 f"(synthesized by {synthesis['backend']} in {synthesis['seconds']} s)")


def _emit(text: str, output: str | None, what: str) -> int:
    """Write ``text`` to ``output`` and say so on stdout, or print it and say what it is on stderr."""
    if output:
        from .fileformat import write_text

        write_text(output, text)
        click.echo(f"wrote {output}: {what}")
    else:
        click.echo(text, nl=False)
        click.echo(what, err=True)
    return int(ExitCode.SUCCESS)


def _replanning(backend: Any, model: Any, problem: dict[str, Any], options: dict[str, str], output: str | None,
                target: str, deadline: Deadline) -> int:
    """A classical backend: check that it plans from the start, then write a replanning controller."""
    if target != "json":
        raise UnsupportedError(f"backend {backend.name} plans classically and replans at run time: only "
                               f"--to json (a replanning controller) is possible; a strategy backend (gr1) "
                               f"gives standalone, symbolic and DOT controllers")
    result = solve(backend, model, options, deadline)
    if result.status is not Status.PLAN:
        reason = result.details.get("reason", "")
        click.echo(f"{model.file}: {backend.name}: {result.status.value}{': ' + str(reason) if reason else ''}",
                   err=True)
        return int(of_status(result.status))
    import json

    from adlne.translate_gr1 import action_variable_names

    from .fileformat import header

    synthesis = {"backend": backend.name, "options": dict(options), "seconds": round(result.seconds, 3),
                 "first_plan": list(result.plan or ())}
    doc = header("replanning", model, problem, synthesis, action_variable_names(model))
    doc["backend"] = backend.name
    doc["options"] = dict(options)
    doc["memory"] = "the rest of the current plan"
    return _emit(json.dumps(doc, indent=1) + "\n", output,
                 f"replanning controller for {model.file}: {backend.name}, first plan of {result.length} steps; "
                 f"it replans when the world interrupts the plan")

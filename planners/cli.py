"""The ``planners`` command: check, show, export, convert, backends, solve, compare, reproduce, bench."""

from __future__ import annotations

import logging
import sys
import time
from pathlib import Path
from typing import Any, Iterator, NoReturn, Sequence

import click

from adlne.errors import LoadError, PlannersError, TimeLimitExceeded
from adlne.limits import Deadline

from . import __version__
from .exitcodes import ExitCode, help_text
from .inputs import Problem, group_files, load_problem, parse_defines
from .lean import COMMAND_START as _COMMAND_START
from .lean import exit_now, process_start as _process_start  # noqa: F401 - the names cli gave before
from .solve_command import diagnostic_text as _diagnostic_text  # noqa: F401
from .solve_command import error_code, format_result, memory_limit, solve_files  # noqa: F401
from .solve_command import guard as _guard

log = logging.getLogger("planners")

define_option = click.option(
    "-D", "defines", multiple=True, metavar="NAME=INT",
    help="Override a `const` of the file (repeatable), e.g. -D N=20.")


def error_record(files: tuple[str, ...], exc: PlannersError) -> dict[str, Any]:
    """The ``--json`` record (compare, explain) of a problem that could not be read: status ``error`` (or ``timeout``), file, line, column."""
    diagnostics = list(exc.diagnostics) if isinstance(exc, LoadError) else []
    first = diagnostics[0] if diagnostics else None
    return {"file": first.pos.file if first is not None else (files[-1] if files else ""),
            "status": "timeout" if isinstance(exc, TimeLimitExceeded) else "error",
            "message": first.message if first is not None else str(exc),
            "line": first.pos.line if first is not None else 0,
            "column": first.pos.col if first is not None else 0,
            "diagnostics": [{"message": d.message, "line": d.pos.line, "column": d.pos.col,
                             "expected": d.expected} for d in diagnostics]}


def _problems(files: Sequence[str], defines: Sequence[str], timeout: float | None, start: float
              ) -> Iterator[tuple[tuple[str, ...], Problem | LoadError | TimeLimitExceeded]]:
    """Load every file group in turn, each under its own ``timeout`` (the first from ``start``, the
    command's start; each later one from the start of its loading); a group that fails keeps its
    diagnostics (or its timeout) so the others go on."""
    defs = parse_defines(defines)
    for k, group in enumerate(group_files(list(files))):
        try:
            yield group, load_problem(group, defs, deadline=Deadline(timeout, start=start if k == 0 else None))
        except (LoadError, TimeLimitExceeded) as exc:
            yield group, exc


def command_started() -> float:
    """When this command started (``main`` records it), for the command's one ``Deadline``."""
    ctx = click.get_current_context(silent=True)
    root = ctx.find_root() if ctx is not None else None
    obj = root.obj if root is not None and isinstance(root.obj, dict) else {}
    return obj.get("started", time.perf_counter())


def positive_seconds(ctx: click.Context, param: click.Parameter, value: float | None) -> float | None:
    """A time limit is a finite number of seconds above 0 (click's range admits nan and inf)."""
    if value is not None and not 0 < value < float("inf"):
        raise click.BadParameter(f"{value} is not a positive number of seconds", ctx, param)
    return value


timeout_option = click.option(
    "--timeout", type=click.FloatRange(min=0, min_open=True), default=None, metavar="SECONDS",
    callback=positive_seconds,
    help="Time limit of each input, from the start of its loading to its answer (> 0).")


COMMANDS_GROUP = "planners.commands"


class PlannersGroup(click.Group):
    """The built-in commands, and those of the entry-point group ``planners.commands``, loaded lazily.

    ``compare``, ``reproduce`` and ``bench`` live in their own packages and are registered in
    ``pyproject.toml`` like any plugin's command, so ``planners solve`` never imports them.
    """

    def _entry_points(self) -> dict[str, Any]:
        from importlib.metadata import entry_points

        found: dict[str, Any] = {}
        for ep in entry_points(group=COMMANDS_GROUP):
            if ep.name not in found and ep.name not in self.commands:
                found[ep.name] = ep
        return found

    def list_commands(self, ctx: click.Context) -> list[str]:
        return sorted(set(self.commands) | set(self._entry_points()))

    def get_command(self, ctx: click.Context, name: str) -> click.Command | None:
        if name in self.commands:
            return self.commands[name]
        ep = self._entry_points().get(name)
        if ep is None:
            return None
        try:
            command = ep.load()
        except Exception as exc:  # a broken plugin command must not break the others
            log.warning("command %s (%s) cannot be loaded: %s", name, ep.value, exc)
            return None
        if not isinstance(command, click.Command):
            log.warning("entry point %s = %s is not a click command", name, ep.value)
            return None
        return command


@click.group(cls=PlannersGroup, context_settings={"help_option_names": ["-h", "--help"]},
             epilog=help_text())
@click.version_option(__version__, prog_name="planners")
@click.option("-v", "--verbose", count=True, help="More log output (-vv for debug).")
@click.pass_context
def main(ctx: click.Context, verbose: int) -> None:
    """Plan, synthesize and compare on ADLnE problems with several backends."""
    ctx.obj = {"started": _COMMAND_START}
    level = logging.WARNING if verbose == 0 else logging.INFO if verbose == 1 else logging.DEBUG
    logging.basicConfig(level=level, format="%(levelname)s %(name)s: %(message)s")


@main.command(epilog="Exit codes: 0 no errors; 33 some input has errors; 23 the time limit.")
@click.argument("files", nargs=-1, required=True)
@define_option
@timeout_option
def check(files: tuple[str, ...], defines: tuple[str, ...], timeout: float | None) -> None:
    """Check FILES (ADLnE, Slugs, or PDDL domain+problem pairs)."""
    def run() -> int:
        from adlne.check import check_model

        code = ExitCode.SUCCESS
        for group, loaded in _problems(files, defines, timeout, command_started()):
            name = group[-1]
            if isinstance(loaded, TimeLimitExceeded):
                code = max(code, ExitCode.OUT_OF_TIME)
                click.echo(f"{name}: timeout: {loaded}", err=True)
                continue
            if isinstance(loaded, LoadError):
                code = max(code, ExitCode.INPUT_ERROR)
                for d in loaded.diagnostics:
                    click.echo(d.format(), err=True)
                continue
            warnings = list(loaded.model.warnings) + check_model(loaded.model) \
                if loaded.model is not None else []
            for w in warnings:
                click.echo(w.format(), err=True)
            from .explain.hooks import assumption_warnings, finding_text  # well-separation, vacuity

            found, skipped = assumption_warnings(loaded.model if loaded.model is not None else loaded.spec)
            for f in found:
                click.echo(finding_text(f), err=True)
            if skipped:
                click.echo(f"{name}: note: {skipped}", err=True)
            what = (f"{len(loaded.model.variables)} variables, {len(loaded.model.actions)} actions"
                    if loaded.model is not None else
                    f"GR(1) specification, {len(loaded.spec.inputs)} inputs, {len(loaded.spec.outputs)} outputs")
            count = len(warnings) + len(found)
            note = f", {count} warning(s)" if count else ""
            click.echo(f"{name}: ok ({what}{note})")
        return code

    sys.exit(_guard(run))


@main.command()
@click.argument("file")
@click.argument("problem", required=False)
@define_option
@click.option("--grounded", is_flag=True, help="Print the grounded task of the classical reading.")
def show(file: str, problem: str | None, defines: tuple[str, ...], grounded: bool) -> None:
    """Show the grounded variables and actions of FILE, with each tag's action numbering."""
    def run() -> None:
        loaded = load_problem((file, problem) if problem else (file,), parse_defines(defines))
        if loaded.model is None:
            from adlne.slugs import to_structuredslugs

            click.echo(to_structuredslugs(loaded.spec))
            return
        if grounded:
            from adlne.grounding.ground import format_task, ground

            click.echo(format_task(ground(loaded.model)))
        else:
            from adlne.show import describe

            click.echo(describe(loaded.model))

    _guard(run)


@main.command()
@click.argument("file")
@click.argument("problem", required=False)
@click.option("--to", "target", type=click.Choice(["slugs", "pddl"]), required=True)
@click.option("-o", "--output", help="Output file (slugs) or folder (pddl); slugs defaults to stdout.")
@define_option
def export(file: str, problem: str | None, target: str, output: str | None, defines: tuple[str, ...]) -> None:
    """Export FILE as a Slugs .structuredslugs game or as a STRIPS PDDL domain and problem."""
    def run() -> None:
        loaded = load_problem((file, problem) if problem else (file,), parse_defines(defines))
        if target == "slugs":
            from adlne.slugs import to_structuredslugs
            from adlne.translate_gr1 import to_gr1

            spec = loaded.spec if loaded.spec is not None else to_gr1(loaded.model)
            text = to_structuredslugs(spec)
            if output:
                Path(output).write_text(text, encoding="utf-8")
                click.echo(f"wrote {output}", err=True)
            else:
                click.echo(text, nl=False)
        else:
            if loaded.model is None:
                raise PlannersError(f"{file}: a GR(1) specification has no classical reading to export")
            if not output:
                raise PlannersError("--to pddl needs -o DIR")
            from adlne.pddl.export import export_pddl

            dom, prob = export_pddl(loaded.model, output)
            click.echo(f"wrote {dom} and {prob}", err=True)

    _guard(run)


@main.command()
@click.argument("domain")
@click.argument("problem")
@click.option("--to", "target", type=click.Choice(["adl"]), default="adl", show_default=True)
@click.option("-o", "--output", help="Output .adl file (default: stdout).")
def convert(domain: str, problem: str, target: str, output: str | None) -> None:
    """Convert a PDDL DOMAIN and PROBLEM into an ADLnE file."""
    def run() -> None:
        from adlne.pddl import load_pddl
        from adlne.pddl.to_adl import model_to_adl

        text = model_to_adl(load_pddl(domain, problem))
        if output:
            Path(output).write_text(text, encoding="utf-8")
        else:
            click.echo(text, nl=False)

    _guard(run)


@main.command()
@click.option("--json", "as_json", is_flag=True, help="One JSON object per backend.")
def backends(as_json: bool) -> None:
    """List the installed backends: name, capabilities, options and where each comes from."""
    from .registry import registered

    rows = []
    for name, reg in registered().items():
        try:
            b = reg.load()
            rows.append({"name": name, "from": f"{reg.distribution} ({reg.value})",
                         "description": b.description, "capabilities": b.capabilities.as_dict(),
                         "options": {k: {"default": o.default, "help": o.help} for k, o in b.options.items()}})
        except Exception as exc:  # a broken plugin must not hide the others
            rows.append({"name": name, "from": f"{reg.distribution} ({reg.value})",
                         "error": f"{type(exc).__name__}: {exc}"})
    if as_json:
        for r in rows:
            import json

            click.echo(json.dumps(r, default=str))
        return
    from rich.console import Console
    from rich.table import Table

    table = Table(title="planners backends")
    for col in ("name", "capabilities", "options", "from"):
        table.add_column(col)
    for r in rows:
        if "error" in r:
            table.add_row(r["name"], f"[red]cannot load: {r['error']}[/red]", "", r["from"])
            continue
        caps = ", ".join(k for k, v in r["capabilities"].items() if v) or "-"
        opts = ", ".join(f"{k}={v['default']}" for k, v in r["options"].items()) or "-"
        table.add_row(r["name"], caps, opts, r["from"])
    Console().print(table)


@main.command("solve", epilog=help_text())
@click.argument("files", nargs=-1, required=True)
@click.option("-b", "--backend", "backend_name", default=None,
              help="Backend name (see `planners backends`); default goap for classical problems, gr1 for games.")
@click.option("--opt", "opts", multiple=True, metavar="KEY=VALUE", help="Backend option (repeatable).")
@timeout_option
@click.option("--memory", default="none", show_default=True, metavar="SIZE",
              help="Memory limit of each input's worker process (address space), e.g. 512M, 2G, none.")
@click.option("--json", "as_json", is_flag=True, help="One JSON object per input, in order, one per line.")
@click.option("--plan-file", "plan_file", is_flag=False, flag_value="sas_plan", default=None, metavar="FILE",
              help="Write each plan as an IPC plan file (default name sas_plan; FILE.1, FILE.2, ... for several inputs).")
@click.option("--policy", "policy_file", default=None, metavar="FILE",
              help="FOND PDDL (gr1): write the policy to FILE (JSON if it ends with .json, PRP-style text "
                   "otherwise; FILE.1, FILE.2, ... for several inputs).")
@define_option
def solve_cmd(files: tuple[str, ...], backend_name: str | None, opts: tuple[str, ...], timeout: float | None,
              memory: str, as_json: bool, plan_file: str | None, defines: tuple[str, ...],
              policy_file: str | None = None) -> None:
    """Solve FILES with one backend, each in its own worker process under the limits.

    Every input gets one answer, in order (with --json, one object per line): a file that is
    missing or cannot be read is an `error` record with its file, line, column and message, and
    the other inputs still run. Without --backend, each input gets goap when it is a classical
    problem and gr1 when it is a game.
    """
    sys.exit(_guard(lambda: solve_files(files, backend_name, opts, timeout, memory, as_json, plan_file, defines,
                                        policy_file, command_started())))


def run(args: Sequence[str] | None = None, prog_name: str = "planners") -> NoReturn:
    """The ``planners`` script (and ``python -m planners``): ``main``, then ``exit_now`` with its code."""
    try:
        main(args=args, prog_name=prog_name)
    except SystemExit as exc:
        exit_now(exc.code)
    exit_now(0)


if __name__ == "__main__":  # pragma: no cover
    run()

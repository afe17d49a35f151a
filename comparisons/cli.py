"""The ``planners compare`` and ``planners reproduce`` commands (registered by ``planners.cli``)."""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any, Callable

import click

from adlne.errors import OptionError, PlannersError
from adlne.limits import Deadline
from adlne.model import Agent, Model

from planners.cli import error_code, error_record, memory_limit, positive_seconds
from planners.progress import Display
from .simulation import DEFAULT_MAX_STEPS, ENVIRONMENTS


def _guarded(fn: Callable[[], int], as_json: bool = False, files: tuple[str, ...] = ()) -> int:
    """Run ``fn``; our errors become messages (with ``--json``, one error record on stdout) and
    exit code 33 (an input error; 23 the time limit), never a traceback."""
    try:
        return fn()
    except PlannersError as exc:
        if as_json:
            click.echo(json.dumps({**error_record(files, exc), "verdict": None}))
        return error_code(exc)


def _guard(fn: Callable[[], int], as_json: bool = False, files: tuple[str, ...] = ()) -> None:
    """``_guarded``, then exit with its code."""
    sys.exit(_guarded(fn, as_json, files))


def parse_agents(items: tuple[str, ...], model: Model) -> tuple[Agent, ...]:
    """``--agent NAME=XVAR,YVAR`` items, checked against the model's variables."""
    out = []
    for item in items:
        name, sep, rest = item.partition("=")
        xy = [p.strip() for p in rest.split(",")]
        if not sep or not name.strip() or len(xy) != 2 or not all(xy):
            raise OptionError(f"--agent {item!r}: expected NAME=XVAR,YVAR, e.g. robot=a_x,a_y")
        for v in xy:
            if v not in model.var:
                raise OptionError(f"--agent {item!r}: {model.file} has no variable {v!r}")
        out.append(Agent(name.strip(), xy[0], xy[1]))
    return tuple(out)


def _load(group: tuple[str, ...], defines: tuple[str, ...], deadline: Deadline | None = None) -> Model:
    """The model of one problem (an .adl file, or a PDDL domain and problem)."""
    from planners.inputs import load_problem, parse_defines

    problem = load_problem(list(group), parse_defines(defines), deadline=deadline)
    if problem.model is None:
        raise PlannersError(f"{problem.file}: a GR(1) specification has no classical reading to "
                            f"compare; compare an .adl or PDDL problem")
    return problem.model


def _groups(files: tuple[str, ...]) -> list[tuple[str, ...]]:
    """The problems named on the command line, in order (each compared on its own)."""
    from planners.inputs import group_files

    return [tuple(g) for g in group_files(list(files))]


@click.command("compare")
@click.argument("files", nargs=-1, required=True)
@click.option("-D", "defines", multiple=True, metavar="NAME=INT",
              help="Override a `const` of the file (repeatable), e.g. -D N=20.")
@click.option("--backends", "backends", default=None, metavar="NAME,...",
              help="Backends to compare (default: every installed one). NAME=module:Class names "
                   "a backend that is not installed.")
@click.option("--opt", "opts", multiple=True, metavar="BACKEND.KEY=VALUE",
              help="A backend option, e.g. --opt sat.encoding=smt (repeatable).")
@click.option("--timeout", type=click.FloatRange(min=0, min_open=True), default=60.0, show_default=True,
              callback=positive_seconds,
              help="Time limit in seconds (> 0) of each backend's solve, of a strategy's synthesis "
                   "and of each replanning.")
@click.option("--sim-timeout", "sim_timeout", type=click.FloatRange(min=0, min_open=True),
              default=600.0, show_default=True, callback=positive_seconds,
              help="Time limit in seconds (> 0) of each controller's whole simulation (its worker).")
@click.option("--memory", default="4G", show_default=True, metavar="SIZE",
              help="Memory limit of each worker process (address space), e.g. 512M, 2G, none.")
@click.option("-j", "--jobs", type=click.IntRange(min=1), default=1, show_default=True,
              help="Backends run in parallel.")
@click.option("--exhaustive", is_flag=True,
              help="Also check from every state: the GR(1) winning region equals the set of "
                   "states from which a plan exists (small problems).")
@click.option("--runs", type=click.IntRange(min=0), default=None, metavar="N",
              help="Simulated runs per controller (default: 100 on problems with an environment, "
                   "none otherwise; 0: no simulation).")
@click.option("--seed", type=int, default=0, show_default=True, help="Seed of the simulated environment.")
@click.option("--env", "env", type=click.Choice(ENVIRONMENTS), default="uniform", show_default=True,
              help="uniform: the environment picks among its moves at random; adversarial: it "
                   "plays to make each controller fail as soon as it can.")
@click.option("--max-steps", type=click.IntRange(min=1), default=DEFAULT_MAX_STEPS, show_default=True,
              help="Step cap of one simulated run.")
@click.option("--agent", "agents", multiple=True, metavar="NAME=XVAR,YVAR",
              help="Declare (or override) which variables hold an agent's grid position, for "
                   "--plot and spatial steps; the file declares them as `agent NAME = (X, Y)`.")
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object per problem, one per line.")
@click.option("--markdown", "as_markdown", is_flag=True, help="Print a Markdown report.")
@click.option("--plot", "plot_dir", type=click.Path(file_okay=False), default=None, metavar="DIR",
              help="Write PNG pictures: sample runs on grid problems, bar charts of the simulation.")
@click.option("--controller", "controllers", multiple=True, metavar="FILE",
              help="Also run an exported controller (planners synthesize -o FILE) as a strategy, "
                   "named by its file name (repeatable).")
def compare_command(files: tuple[str, ...], defines: tuple[str, ...], backends: str | None,
                    opts: tuple[str, ...], timeout: float, sim_timeout: float, memory: str, jobs: int,
                    exhaustive: bool,
                    runs: int | None, seed: int, env: str, max_steps: int, agents: tuple[str, ...],
                    as_json: bool, as_markdown: bool, plot_dir: str | None,
                    controllers: tuple[str, ...] = ()) -> None:
    """Run every backend on each problem: the verdict of Corollary 3.1.2 and, on problems with an
    environment, the simulation of every controller against it.

    \b
    Verdict: equivalent (every backend agrees with the reference semantics, every plan is
    valid and optimal), not_equivalent (each disagreement is listed), or not_applicable
    (a condition of the corollary is broken; its source line is shown).
    Simulation: the GR(1) strategy runs as it is; a classical plan is executed step by step,
    interrupted and replanned when its next action is not enabled or would break a guarantee
    where the environment is now. Counted: collisions (moves that break a guarantee),
    interrupts, spatial and time steps, planning time, and a shortest failing trace.
    Agents: `agent robot = (a_x, a_y)` in the file (or --agent robot=a_x,a_y) says which
    variables are a grid position; the system's agent is the one a SYS action moves.
    --json keys: file, conditions, verdict, equivalence, results (planners solve --json per
    backend), simulation (per backend), exhaustive.

    Verdicts compare like with like: a plan claimed shortest against the reference's
    breadth-first search, one claimed cheapest against its uniform-cost search, any other plan
    on validity; `equivalent` needs two answering backends (else `inconclusive`).

    Exit status: 0 (equivalent, inconclusive or not_applicable); 1 not_equivalent (the
    backends disagree where they must agree); 33 the problem cannot be read (with --json, an
    error record with its file, line and column); 2 a usage error.
    """
    def run(group: tuple[str, ...], plots: str | None) -> int:
        from .compare import Settings, compare
        from .equivalence import NOT_EQUIVALENT
        from .selection import parse_backend_options, select_backends

        if as_json and as_markdown:
            raise OptionError("--json and --markdown cannot be combined")
        memory_mb = memory_limit(memory)
        model = _load(group, defines, Deadline(timeout))
        refs = select_backends(backends)
        if not refs:
            raise PlannersError("no backend is installed (see `planners backends`)")
        refs, controller_options = _with_controllers(refs, controllers)
        backend_options = parse_backend_options(opts, [r.name for r in refs if r.name not in controller_options])
        backend_options.update(controller_options)
        settings = Settings(tuple(refs), backend_options,
                            timeout, memory_mb, jobs, exhaustive, runs, seed, env, max_steps,
                            parse_agents(agents, model), simulation_timeout=sim_timeout)
        _check_options(refs, settings.options)
        totals = {f"simulate:{r.name}": settings.runs_for(model) for r in refs}
        with Display(not (as_json or as_markdown), totals=totals) as bar:
            result = compare(model, settings, bar)
        if plots:
            from .plots import write_plots

            written = write_plots(result, Path(plots))
            for p in written:
                click.echo(f"wrote {p}", err=True)
        if as_json:
            from .report import to_json

            click.echo(json.dumps(to_json(result), default=str))
        elif as_markdown:
            from .report import to_markdown

            click.echo(to_markdown(result), nl=False)
        else:
            from rich.console import Console

            from .report import render

            render(result, Console(soft_wrap=True))
        return 1 if result.verdict.verdict == NOT_EQUIVALENT else 0

    groups = _groups(files)
    codes = []
    for group in groups:                     # one report (one JSON record) per problem, in order
        plots = plot_dir if plot_dir is None or len(groups) == 1 else str(Path(plot_dir) / Path(group[-1]).stem)
        codes.append(_guarded(lambda: run(group, plots), as_json, group))
    sys.exit(max(codes))


def _check_options(refs: list[Any], options: dict[str, dict[str, str]]) -> None:
    """Refuse a bad ``--opt`` before any worker starts (its message names the valid values).

    Only the backends given options are loaded here; the others are imported in their workers
    only, so that a plugin whose import crashes is still contained.
    """
    from planners.base import parse_options

    for ref in refs:
        if options.get(ref.name):
            try:
                backend = ref.load()
            except Exception:  # noqa: BLE001 - a plugin that cannot even be imported: its worker reports it
                continue
            parse_options(backend, options[ref.name])


def _with_controllers(refs: list[Any], controllers: tuple[str, ...]) -> tuple[list[Any], dict[str, dict[str, str]]]:
    """``--controller FILE``: each file joins as the strategy backend of ``planners.runtime.adapter``."""
    from .selection import BackendRef

    out = list(refs)
    options: dict[str, dict[str, str]] = {}
    for path in controllers:
        if not Path(path).is_file():
            raise OptionError(f"--controller {path}: no such file")
        name = Path(path).name
        if name in options or any(r.name == name for r in refs):
            raise OptionError(f"--controller {path}: the name {name!r} is taken; rename the file")
        out.append(BackendRef(name, "planners.runtime.adapter:ControllerBackend"))
        options[name] = {"file": str(Path(path).resolve())}
    return out, options


@click.command("reproduce")
@click.option("-o", "--output", default="docs/reproduction.md", show_default=True,
              help="The Markdown file to write.")
@click.option("--runs", type=int, default=10000, show_default=True,
              help="Simulated runs on dynamic_navigation (table 4.4).")
@click.option("--seed", type=int, default=0, show_default=True)
@click.option("--examples", "examples_dir", default="examples", show_default=True,
              type=click.Path(file_okay=False, exists=True), help="Folder of the thesis examples.")
@click.option("--timeout", type=float, default=600.0, show_default=True,
              help="Time limit of each synthesis in seconds.")
def reproduce_command(output: str, runs: int, seed: int, examples_dir: str, timeout: float) -> None:
    """Reproduce the thesis's tables 4.4 and 4.5 and write them as Markdown (docs/reproduction.md)."""
    def run() -> int:
        from .reproduction import reproduce

        text = reproduce(Path(examples_dir), runs=runs, seed=seed, timeout=timeout,
                         log=lambda msg: click.echo(msg, err=True))
        Path(output).parent.mkdir(parents=True, exist_ok=True)
        Path(output).write_text(text, encoding="utf-8")
        click.echo(f"wrote {output}", err=True)
        return 0

    _guard(run)

"""``planners bench`` (and ``python -m benchmarks.run``): run a campaign, write the results, print the table."""

from __future__ import annotations

import logging
from pathlib import Path

import click

from .peers import PEERS
from .report import markdown, write_results
from .run import RESULTS, run_campaign


def command_line(ctx: click.Context) -> str:
    """The command: the program, then each option given on the command line (in the command's order)."""
    parts = [ctx.command_path]
    for param in ctx.command.params:
        if ctx.get_parameter_source(param.name) is not click.core.ParameterSource.COMMANDLINE:
            continue
        value = ctx.params[param.name]
        flag = param.opts[0]
        if getattr(param, "is_flag", False):
            parts.append(flag)
        elif isinstance(value, tuple):
            parts += [f"{flag} {v}" for v in value]
        else:
            parts.append(f"{flag} {value}")
    return " ".join(parts)


@click.group("bench", invoke_without_command=True)
@click.option("--quick", is_flag=True, help="the quick campaign (a minute or two) instead of the full one")
@click.option("--scheduler", metavar="ADDRESS", help="run on an existing Dask cluster (tcp://HOST:PORT) "
              "instead of a local process pool")
@click.option("--repeat", type=click.IntRange(1), default=3, show_default=True,
              help="runs of every problem and solver (the table shows medians)")
@click.option("--jobs", type=click.IntRange(1), default=None,
              help="local worker processes [default: the number of cores]")
@click.option("--timeout", type=click.FloatRange(0, min_open=True), default=None,
              help="seconds per run [default: 20 quick, 60 full]")
@click.option("--backend", "backends", multiple=True, metavar="NAME",
              help="only this backend of ours (repeatable) [default: every installed one]")
@click.option("--peer", "peers", multiple=True, type=click.Choice(PEERS),
              help="only this peer (repeatable) [default: every available one]")
@click.option("--no-peers", is_flag=True, help="run no peers")
@click.option("--family", "families", multiple=True, metavar="NAME",
              help="only this family or kind (vault, grid, obstacles, counter, chain, random, tgrid, "
                   "crossing, switching, dynamic_navigation, blocks, ..., or deterministic, game, strips)")
@click.option("--out", "out_dir", type=click.Path(file_okay=False, path_type=Path), default=RESULTS,
              show_default=True, help="where the JSON, latest.md and the plot go")
@click.option("--no-plot", is_flag=True, help="do not draw the scaling plot")
@click.option("-q", "--quiet", is_flag=True, help="no progress lines")
@click.pass_context
def bench_command(ctx: click.Context, quick: bool, scheduler: str | None, repeat: int, jobs: int | None, timeout: float | None,
                  backends: tuple[str, ...], peers: tuple[str, ...], no_peers: bool,
                  families: tuple[str, ...], out_dir: Path, no_plot: bool, quiet: bool) -> None:
    """Benchmark our backends side by side with omega, pyperplan, Fast Downward and Slugs (``bench fond``: the FOND suite)."""
    if ctx.invoked_subcommand is not None:
        return
    logging.basicConfig(level=logging.WARNING)
    command = command_line(click.get_current_context())

    def progress(done: int, total: int, rec: dict) -> None:
        if not quiet:
            click.echo(f"[{done}/{total}] {rec['problem']} / {rec['solver']}: {rec['status']} "
                       f"{rec.get('seconds', 0):.3f} s", err=True)

    try:
        doc = run_campaign(quick=quick, repeat=repeat, jobs=jobs, scheduler=scheduler, timeout=timeout,
                           backends=backends or None, peers=() if no_peers else (peers or None),
                           families=families or None, progress=progress, command=command)
    except ValueError as exc:
        raise click.UsageError(str(exc)) from None
    paths = write_results(doc, out_dir, plot=not no_plot)
    click.echo(markdown(doc))
    for what, path in paths.items():
        click.echo(f"{what}: {path}", err=True)


@bench_command.command("fond")
@click.argument("root", metavar="DIR", type=click.Path(exists=True, file_okay=False, path_type=Path))
@click.option("--timeout", type=click.FloatRange(0, min_open=True), default=60.0, show_default=True,
              help="seconds per instance (loading, grounding and search)")
@click.option("--jobs", type=click.IntRange(1), default=2, show_default=True, help="worker processes")
@click.option("--memory", default="4G", show_default=True, metavar="SIZE", help="memory limit per worker (or none)")
@click.option("--solution", type=click.Choice(["strong-cyclic", "strong"]), default="strong-cyclic",
              show_default=True, help="the kind of policy")
@click.option("--domain", "domains", multiple=True, metavar="NAME", help="only this domain (repeatable)")
@click.option("--every", type=click.IntRange(1), default=1, show_default=True, metavar="K",
              help="only every K-th instance of each domain (the first, the K+1-th, ...): a quick round")
@click.option("--check-seconds", type=click.FloatRange(0, min_open=True), default=None,
              help="budget of the independent policy check per instance [default: max(30, timeout)]")
@click.option("--out", "out_dir", type=click.Path(file_okay=False, path_type=Path), default=RESULTS,
              show_default=True, help="where fond.json, fond.md and the journal fond.jsonl (a record per line "
              "as each instance ends) go")
@click.option("-q", "--quiet", is_flag=True, help="no progress lines")
def fond_command(root: Path, timeout: float, jobs: int, memory: str, solution: str, domains: tuple[str, ...],
                 every: int, check_seconds: float | None, out_dir: Path, quiet: bool) -> None:
    """The FOND suite in DIR (domain folders and labels.csv): coverage beside PRP, Paladinus, FOND-SAT, CFOND-ASP."""
    from planners.runner import parse_memory

    from . import fond_bench

    logging.basicConfig(level=logging.WARNING)
    ctx = click.get_current_context()
    command = f"planners bench fond {root}"
    for p in ctx.command.params:
        if p.name == "root" or ctx.get_parameter_source(p.name) is not click.core.ParameterSource.COMMANDLINE:
            continue
        value = ctx.params[p.name]
        if getattr(p, "is_flag", False):
            command += f" {p.opts[-1]}"
        else:
            command += "".join(f" {p.opts[0]} {v}" for v in (value if isinstance(value, tuple) else (value,)))

    def progress(done: int, total: int, inst, rec: dict) -> None:
        if not quiet:
            click.echo(f"[{done}/{total}] {inst.name}: {rec['status']} {rec.get('seconds', 0):.1f} s"
                       + (f", policy {rec.get('policy_size')}" if rec["status"] == "realizable" else ""), err=True)

    try:
        memory_mb = parse_memory(memory)
        out_dir.mkdir(parents=True, exist_ok=True)
        journal = out_dir / "fond.jsonl"
        journal.write_text("", encoding="utf-8")
        doc = fond_bench.run_campaign(root, timeout, jobs, memory_mb, solution, domains, check_seconds, progress,
                                      journal, every)
    except ValueError as exc:
        raise click.UsageError(str(exc)) from None
    paths = fond_bench.write(doc, out_dir, command)
    click.echo(fond_bench.markdown(doc, command))
    for what, path in paths.items():
        click.echo(f"{what}: {path}", err=True)

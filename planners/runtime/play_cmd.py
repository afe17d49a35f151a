"""``planners play FILE``: play the environment against the controller, or the system against the counter-strategy.

The terminal loop around ``play.EnvPlay`` and ``play.SysPlay``, drawn with ``rich``. Input is read
line by line from standard input (a test writes the lines), so the same session can be scripted:
``printf '1\\n2\\nq\\n' | planners play examples/tgrid.adl``.
"""

from __future__ import annotations

import sys
from functools import partial
from typing import Any, Mapping, Sequence

import click

from adlne.errors import OptionError
from adlne.limits import Deadline
from adlne.model import Model
from planners.bounded import bounded
from planners.exitcodes import ExitCode

from .cli_common import load_model, run_command
from .core import RECOVERY_POLICIES, AssumptionViolation, ControllerError
from .play import EnvPlay, SysPlay, changes_text, choice_text, goals_text, parse_assignment

ENV_HELP = ("a number takes that move; r: a random move; NAME=VALUE ...: any input (to test the "
            "assumption check); q: quit")
SYS_HELP = "a number takes that choice; q: quit"


class Terminal:
    """Lines in, ``rich`` out."""

    def __init__(self) -> None:
        from rich.console import Console

        self.console = Console(highlight=False, soft_wrap=True)
        self.stdin = sys.stdin

    def ask(self, prompt: str) -> str | None:
        """The next line (None at the end of the input)."""
        self.console.print(prompt, end="")
        line = self.stdin.readline()
        if not line:
            self.console.print()
            return None
        if not (hasattr(self.stdin, "isatty") and self.stdin.isatty()):
            self.console.print(line.strip())   # a scripted session reads like a typed one
        return line.strip()

    def state(self, model: Model, state: Mapping[str, int], before: Mapping[str, int] | None,
              title: str) -> None:
        """The state as a table; changed values are marked."""
        from rich.table import Table

        table = Table(title=title, title_justify="left")
        table.add_column("variable")
        table.add_column("value", justify="right")
        for v in model.variables:
            value = str(state[v.name])
            if before is not None and before[v.name] != state[v.name]:
                value = f"[bold yellow]{before[v.name]} -> {state[v.name]}[/bold yellow]"
            table.add_row(v.name, value)
        self.console.print(table)
        self.console.print(goals_text(model, state))

    def numbered(self, items: Sequence[str], limit: int = 60) -> None:
        """A numbered list (the first ``limit``)."""
        for i, text in enumerate(items[:limit], 1):
            self.console.print(f"  {i:>3}. {text}")
        if len(items) > limit:
            self.console.print(f"  ... and {len(items) - limit} more (type NAME=VALUE to give one of them)")


def play_environment(term: Terminal, session: EnvPlay, max_steps: int) -> int:
    """The user moves the world; the controller answers."""
    model = session.model
    names = [v.name for v in model.variables]
    term.console.print(f"You play the environment of {model.file}; the controller answers. {ENV_HELP}.")
    while len(session.turns) < max_steps:
        options = session.options()
        last = session.turns[-1].state if session.turns else None
        if last is None:
            term.console.print("Initial states allowed by Init:")
            term.numbered([", ".join(f"{n}={s[n]}" for n in names) for s in options])
        else:
            term.console.print("Moves the assumptions allow:")
            term.numbered([changes_text(last, s, names) for s in options])
            if not options:
                term.console.print("The environment has no move: the play ends.")
                break
        line = term.ask("move> ")
        if line is None or line in ("q", "quit"):
            break
        if line in ("h", "?", "help"):
            term.console.print(ENV_HELP)
            continue
        try:
            if line == "r":
                target = session.random_option()
            elif line.isdigit():
                k = int(line)
                if not 1 <= k <= len(options):
                    term.console.print(f"[red]choose 1..{len(options)}[/red]")
                    continue
                target = options[k - 1]
            else:
                target = parse_assignment(model, line, last or options[0])
            if target is None:
                continue
            turn = session.play(target)
        except AssumptionViolation as exc:
            term.console.print(f"[red]the controller refuses: {exc}[/red]")
            continue
        except ControllerError as exc:
            term.console.print(f"[red]{exc}[/red]")
            continue
        term.state(model, turn.state, last, f"step {len(session.turns) - 1}")
        for b in turn.broken:
            term.console.print(f"[red]guarantee broken: {b}[/red]")
        if turn.note:
            term.console.print(f"[magenta]{turn.note}[/magenta]")
        memory = f"  (memory: {turn.memory})" if isinstance(turn.memory, int) else ""
        term.console.print(f"controller: [bold green]{choice_text(turn.actions)}[/bold green]{memory}")
    term.console.print(f"played {len(session.turns)} steps")
    return int(ExitCode.SUCCESS)


def play_system(term: Terminal, session: SysPlay, max_steps: int) -> int:
    """The user chooses the system's actions; the counter-strategy moves the world."""
    model = session.model
    term.console.print(f"{model.file} is unrealizable: you play the system against the environment's "
                       f"counter-strategy. {SYS_HELP}.")
    before = None
    seen: dict[Any, int] = {}
    while len(session.turns) < max_steps and not session.over:
        term.state(model, session.state, before, f"step {len(session.turns)}")
        if session.state in seen:
            term.console.print(f"(the state of step {seen[session.state]} again)")
        seen.setdefault(session.state, len(session.turns))
        choices = session.choices()
        term.console.print("Your choices:")
        term.numbered([choice_text(c) for c in choices])
        line = term.ask("choice> ")
        if line is None or line in ("q", "quit"):
            break
        if not line.isdigit() or not 1 <= int(line) <= len(choices):
            term.console.print(f"[red]choose 1..{len(choices)}[/red] ({SYS_HELP})")
            continue
        before = session.state
        session.choose(choices[int(line) - 1])
    if session.over:
        term.state(model, session.state, before, f"step {len(session.turns)}")
        term.console.print(f"[red]{session.over}[/red]")
    term.console.print(f"played {len(session.turns)} steps")
    return int(ExitCode.SUCCESS)


@click.command("play")
@click.argument("files", nargs=-1, required=True)
@click.option("-D", "defines", multiple=True, metavar="NAME=INT", help="Override a `const` of the file.")
@click.option("--controller", "controller_file", default=None, metavar="FILE",
              help="Play against this controller file (default: synthesize one with gr1).")
@click.option("--opt", "opts", multiple=True, metavar="KEY=VALUE", help="gr1 option (repeatable).")
@click.option("--recovery", type=click.Choice(RECOVERY_POLICIES), default="stop", show_default=True,
              help="What the controller does with an input outside the assumptions.")
@click.option("--max-steps", type=int, default=1000, show_default=True, help="Stop after this many steps.")
@click.option("--seed", type=int, default=0, show_default=True, help="Seed of the random move (r).")
@click.option("--timeout", type=float, default=None,
              help="Time limit in seconds for loading, synthesis and export (not for the session).")
def play_command(files: tuple[str, ...], defines: tuple[str, ...], controller_file: str | None,
                 opts: tuple[str, ...], recovery: str, max_steps: int, seed: int, timeout: float | None) -> None:
    """Play FILE interactively: you are the environment and the controller answers, or, when the
    specification is unrealizable, you are the system against the environment's counter-strategy.

    \b
    Each turn shows the state (changes marked), which Goals and Fairness conditions hold, the
    moves allowed and the answer. As the environment you may also type NAME=VALUE pairs for an
    input that breaks the assumptions: the controller refuses (--recovery stop) or re-enters
    its strategy (--recovery reenter). Lines are read from standard input, so a session can be
    scripted: printf '2\\n1\\nq\\n' | planners play examples/tgrid.adl
    """
    run_command(partial(play, files=files, defines=defines, controller_file=controller_file, opts=opts,
                        recovery=recovery, max_steps=max_steps, seed=seed), timeout, in_worker=False)


def play(deadline: Deadline, files: Sequence[str], defines: Sequence[str], controller_file: str | None,
         opts: Sequence[str], recovery: str, max_steps: int, seed: int) -> int:
    """The body of ``planners play``: load or synthesize the controller under ``deadline``, then play."""
    if max_steps < 1:
        raise OptionError("--max-steps must be at least 1")
    model, _source, _defs = load_model(files, defines, deadline)
    term = Terminal()
    if controller_file is not None:
        from . import load_controller

        ctl = load_controller(controller_file, model, recovery)
        return play_environment(term, EnvPlay(model, ctl, seed), max_steps)
    from planners.inputs import parse_opts
    from planners.registry import get

    strategy = get("gr1").synthesize(model, parse_opts(opts), deadline)  # type: ignore[attr-defined]
    if strategy.realizable:
        from .explicit import ExplicitController, table_of

        table = bounded(table_of, (strategy, model), deadline, "exporting the controller")
        return play_environment(term, EnvPlay(model, ExplicitController(table, model, recovery), seed), max_steps)
    from adlne.translate_gr1 import action_variable_names

    session = SysPlay(model, strategy.counter_controller(), action_variable_names(model))
    return play_system(term, session, max_steps)

"""PNG pictures of a comparison with ``matplotlib``: sample runs on grid problems and bar charts.

A grid problem is one whose agents are declared, in the ``.adl`` file (``agent robot = (a_x,
a_y)``) or with ``--agent NAME=XVAR,YVAR``. The system's agent is the one whose position a
``SYS`` tag writes; the others are the environment's. For each simulated controller the first
sample run is drawn as the thesis's figure 4.7 (the system's path over the grid, the
environment's agents over time) and as snapshots at several time steps (figure 4.9). Cells that
a guarantee forbids whatever the environment does (walls, the border) are grey.
"""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")  # noqa: E402 - files only, no display
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.colors import ListedColormap  # noqa: E402

from adlne.expr import current_names, holds, next_names  # noqa: E402
from adlne.model import Agent, Model  # noqa: E402
from adlne.semantics import State  # noqa: E402

from .compare import Comparison  # noqa: E402
from .simulation import Run, SimulationStats  # noqa: E402
from .world import World  # noqa: E402

log = logging.getLogger(__name__)
SNAPSHOTS = 6
ENV_MARKERS = ("s", "^", "D", "v", "P", "X", "h")


def system_agent(model: Model, agents: tuple[Agent, ...]) -> Agent | None:
    """The agent whose position the system writes."""
    world = World(model)
    written = set(world.sys_vars)
    for a in agents:
        if a.x in written or a.y in written:
            return a
    return None


def blocked_cells(model: Model, agent: Agent, state: State) -> set[tuple[int, int]]:
    """Cells that a guarantee reading only the agent's position forbids (walls, border)."""
    own = {agent.x, agent.y}
    static = [g.formula for g in model.guarantees
              if (current_names(g.formula) | next_names(g.formula)) <= own]
    out = set()
    for x in model.var[agent.x].domain:
        for y in model.var[agent.y].domain:
            s = {**state, agent.x: x, agent.y: y}
            if not all(holds(f, s, s) for f in static):
                out.add((x, y))
    return out


def _grid(ax: Any, model: Model, agent: Agent, walls: set[tuple[int, int]]) -> None:
    xs, ys = model.var[agent.x].domain, model.var[agent.y].domain
    import numpy as np

    img = np.zeros((len(ys), len(xs)))
    for (x, y) in walls:
        img[y - ys.start, x - xs.start] = 1
    ax.imshow(img, origin="lower", cmap=ListedColormap(["white", "#bbbbbb"]), vmin=0, vmax=1,
              extent=(xs.start - 0.5, xs.stop - 0.5, ys.start - 0.5, ys.stop - 0.5))
    ax.set_xticks(list(xs))
    ax.set_yticks(list(ys))
    ax.set_xticks([x - 0.5 for x in xs], minor=True)
    ax.set_yticks([y - 0.5 for y in ys], minor=True)
    ax.grid(which="minor", color="#dddddd", linewidth=0.5)
    ax.tick_params(labelsize=7)
    ax.set_xlabel(agent.x)
    ax.set_ylabel(agent.y)


def _positions(run: Run, agent: Agent) -> list[tuple[int, int]]:
    return [(s[agent.x], s[agent.y]) for s in run.states]


def plot_run(model: Model, run: Run, backend: str, agent: Agent, others: tuple[Agent, ...],
             path: Path) -> Path:
    """Figure 4.7: the system's path and the environment's agents over the whole run."""
    walls = blocked_cells(model, agent, run.states[0])
    fig, ax = plt.subplots(figsize=(6, 6.5))
    _grid(ax, model, agent, walls)
    steps = len(run.states)
    cmap = plt.get_cmap("viridis")
    for i, other in enumerate(others):
        pts = _positions(run, other)
        ax.scatter([p[0] for p in pts], [p[1] for p in pts], c=range(steps), cmap="autumn",
                   marker=ENV_MARKERS[i % len(ENV_MARKERS)], s=60, alpha=0.35,
                   label=f"{other.name} (environment)")
    pts = _positions(run, agent)
    ax.plot([p[0] for p in pts], [p[1] for p in pts], color="#1f4e9a", linewidth=1.5, zorder=3)
    sc = ax.scatter([p[0] for p in pts], [p[1] for p in pts], c=range(steps), cmap=cmap, s=22, zorder=4,
                    label=f"{agent.name} (system)")
    ax.scatter([pts[0][0]], [pts[0][1]], marker="o", s=160, facecolors="none", edgecolors="red",
               linewidths=2, zorder=5, label="start")
    for t in run.collisions:
        p = pts[t + 1]
        ax.scatter([p[0]], [p[1]], marker="x", s=160, color="red", linewidths=2.5, zorder=6)
    if run.collisions:
        ax.scatter([], [], marker="x", color="red", label="collision")
    fig.colorbar(sc, ax=ax, label="time step", shrink=0.7)
    ax.set_title(f"{backend}: sample run, {steps - 1} steps"
                 f"{', goal reached' if run.reached_goal else ', goal not reached'}"
                 f"{f', {len(run.collisions)} collision(s)' if run.collisions else ''}", fontsize=10)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.08), ncol=3, fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_snapshots(model: Model, run: Run, backend: str, agent: Agent, others: tuple[Agent, ...],
                   path: Path) -> Path:
    """Figure 4.9: the system and the environment's agents at several time steps."""
    walls = blocked_cells(model, agent, run.states[0])
    last = len(run.states) - 1
    times = sorted({round(i * last / (SNAPSHOTS - 1)) for i in range(SNAPSHOTS)}) if last else [0]
    cols = 3
    rows = (len(times) + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(4 * cols, 4.2 * rows), squeeze=False)
    pts = _positions(run, agent)
    for k, ax in enumerate(axes.flat):
        if k >= len(times):
            ax.axis("off")
            continue
        t = times[k]
        _grid(ax, model, agent, walls)
        ax.plot([p[0] for p in pts[: t + 1]], [p[1] for p in pts[: t + 1]], color="#1f4e9a",
                linewidth=1, alpha=0.6)
        ax.scatter([pts[t][0]], [pts[t][1]], s=140, color="#1f4e9a", zorder=4)
        for i, other in enumerate(others):
            s = run.states[t]
            ax.scatter([s[other.x]], [s[other.y]], s=140, color="#d62728",
                       marker=ENV_MARKERS[i % len(ENV_MARKERS)], zorder=4)
        hit = " (collision)" if t - 1 in run.collisions else ""
        ax.set_title(f"time = {t}{hit}", fontsize=9)
    fig.suptitle(f"{backend}: {agent.name} (blue) and "
                 f"{', '.join(o.name for o in others) or 'no other agent'} (red)", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


BARS = (("collisions", "collisions"), ("interrupts", "interrupts"),
        ("avg_spatial_steps", "average spatial steps per run"),
        ("avg_time_steps", "average time steps per run"))


def plot_bars(stats: dict[str, SimulationStats], path: Path, title: str) -> Path:
    """Bar charts of the simulation's figures, one panel per figure, one bar per controller."""
    names = list(stats)
    fig, axes = plt.subplots(1, len(BARS), figsize=(3.2 * len(BARS), 3.4))
    colors = plt.get_cmap("tab10")
    for ax, (attr, label) in zip(axes, BARS):
        values = [getattr(stats[n], attr) or 0 for n in names]
        bars = ax.bar(names, values, color=[colors(i) for i in range(len(names))])
        ax.bar_label(bars, labels=[f"{v:.1f}" if isinstance(v, float) else str(v) for v in values],
                     fontsize=8)
        ax.set_title(label, fontsize=9)
        ax.tick_params(labelsize=8)
        ax.margins(y=0.15)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def write_plots(c: Comparison, folder: Path) -> list[Path]:
    """Every picture of a comparison in ``folder``; the paths written."""
    stats = {n: s for n, s in c.simulation.items() if isinstance(s, SimulationStats)}
    if not stats:
        log.warning("nothing to plot: no controller was simulated")
        return []
    folder.mkdir(parents=True, exist_ok=True)
    stem = Path(c.file).stem
    written = [plot_bars(stats, folder / f"{stem}_simulation.png",
                         f"{stem}: {c.settings.runs_for(c.model)} runs, {c.settings.env} environment")]
    agent = system_agent(c.model, c.agents)
    if agent is None:
        log.warning("no sample-run pictures: no agent of the system is declared "
                    "(`agent NAME = (X, Y)` in the file, or --agent NAME=X,Y)")
        return written
    others = tuple(a for a in c.agents if a != agent)
    for name, s in stats.items():
        if not s.samples:
            continue
        safe = name.replace("/", "_").replace(":", "_")
        written.append(plot_run(c.model, s.samples[0], name, agent, others, folder / f"{stem}_{safe}_run.png"))
        written.append(plot_snapshots(c.model, s.samples[0], name, agent, others,
                                      folder / f"{stem}_{safe}_snapshots.png"))
    return written

"""Benchmark results: medians per problem and solver, ratios to each peer, the Markdown table, the plot.

A ratio is our backend's median seconds divided by the peer's on the same problem (below 1: we
are faster), computed only where both gave an answer (a plan, no plan, realizable or
unrealizable); where only the peer timed out, the ratio is bounded by our median over its time
limit (``bounds``). Where decided answers disagree on solvability, the problem is marked.
"""

from __future__ import annotations

import json
import math
import statistics
from collections import Counter, defaultdict
from pathlib import Path
from typing import Any, Iterable

DECIDED = ("plan", "no_plan", "realizable", "unrealizable")
SOLVED = ("plan", "realizable")


def _median(xs: list[float]) -> float | None:
    return statistics.median(xs) if xs else None


def summarise(records: Iterable[dict]) -> list[dict[str, Any]]:
    """One row per problem and solver (warm-up runs, ``repeat < 0``, are left out)."""
    groups: dict[tuple[str, str], list[dict]] = defaultdict(list)
    for r in records:
        if r.get("repeat", 0) >= 0:
            groups[(r["problem"], r["solver"])].append(r)
    rows = []
    for (problem, solver), runs in groups.items():
        runs.sort(key=lambda r: r["repeat"])
        status = Counter(r["status"] for r in runs).most_common(1)[0][0]
        answered = [r for r in runs if r["status"] in DECIDED]
        seconds = [r["seconds"] for r in answered]
        peaks = [r["peak_mb"] for r in runs if r.get("peak_mb") is not None]
        extra = [r["peak_mb"] - r["start_mb"] for r in runs
                 if r.get("peak_mb") is not None and r.get("start_mb") is not None]
        first = runs[0]
        reason = next((r["reason"] for r in runs if r.get("reason") and r["status"] not in DECIDED), "")
        rows.append({"problem": problem, "family": first["family"], "size": first["size"],
                     "kind": first["kind"], "solver": solver, "peer": first["peer"], "status": status,
                     "statuses": sorted({r["status"] for r in runs}), "runs": len(runs),
                     "answered": len(answered), "median_seconds": _median(seconds),
                     "min_seconds": min(seconds) if seconds else None,
                     "max_seconds": max(seconds) if seconds else None,
                     "length": next((r["length"] for r in answered if r.get("length") is not None), None),
                     "cost": next((r["cost"] for r in answered if r.get("cost") is not None), None),
                     "peak_mb": max(peaks) if peaks else None,
                     "run_mb": max(0.0, max(extra)) if extra else None, "reason": reason,
                     "timeout": first.get("timeout")})
    _add_ratios(rows)
    rows.sort(key=lambda r: (_kind_rank(r["kind"]), r["family"], r["size"], r["problem"], r["peer"], r["solver"]))
    return rows


def _kind_rank(kind: str) -> int:
    return {"deterministic": 0, "classical": 1, "game": 2, "strips": 3}.get(kind, 4)


def _add_ratios(rows: list[dict]) -> None:
    by_problem: dict[str, list[dict]] = defaultdict(list)
    for r in rows:
        by_problem[r["problem"]].append(r)
    for group in by_problem.values():
        decided = {r["status"] in SOLVED for r in group if r["status"] in DECIDED}
        peers = [r for r in group if r["peer"] and r["status"] in DECIDED and r["median_seconds"]]
        late = [r for r in group if r["peer"] and r["status"] == "timeout" and r.get("timeout")]
        for r in group:
            r["disagrees"] = len(decided) > 1
            r["ratios"], r["bounds"] = {}, {}
            if r["peer"] or r["status"] not in DECIDED or r["median_seconds"] is None:
                continue
            for p in peers:
                r["ratios"][p["solver"]] = r["median_seconds"] / p["median_seconds"]
            for p in late:  # the peer gave no answer in its time limit: the ratio is below this
                r["bounds"][p["solver"]] = r["median_seconds"] / p["timeout"]


def ratio_summary(rows: list[dict]) -> list[dict[str, Any]]:
    """Per backend and peer: the geometric mean of the ratios, over how many problems, faster on how many."""
    found: dict[tuple[str, str], list[float]] = defaultdict(list)
    for r in rows:
        for peer, ratio in r.get("ratios", {}).items():
            if ratio > 0:
                found[(r["solver"], peer)].append(ratio)
    out = []
    for (solver, peer), ratios in sorted(found.items()):
        geo = math.exp(sum(math.log(x) for x in ratios) / len(ratios))
        out.append({"backend": solver, "peer": peer, "problems": len(ratios), "geomean": geo,
                    "faster": sum(x < 1 for x in ratios), "best": min(ratios), "worst": max(ratios)})
    return out


# ---------------------------------------------------------------------------------------------
# Markdown


def _s(x: float | None) -> str:
    if x is None:
        return "–"
    if x >= 100:
        return f"{x:.0f}"
    if x >= 1:
        return f"{x:.2f}"
    return f"{x:.3f}" if x >= 0.001 else f"{x:.1e}"


def _ratio(x: float | None) -> str:
    if x is None:
        return ""
    if x < 0.01:
        return f"{x:.1g}×"
    return f"{x:.2f}×" if x < 100 else f"{x:.0f}×"


def _mem(r: dict) -> str:
    if r.get("peak_mb") is None:
        return "–"
    extra = f" (+{r['run_mb']:.0f})" if r.get("run_mb") is not None else ""
    return f"{r['peak_mb']:.0f}{extra}"


def markdown(doc: dict[str, Any]) -> str:
    """The results as Markdown: where and how they were made, the ratio summary, every row."""
    rows = doc["summary"]
    peers = [name for name, s in doc["solvers"].items() if s["peer"]]
    m, st = doc["machine"], doc["settings"]
    pk = m["packages"]
    libs = ", ".join(f"{k} {v}" for k, v in pk.items() if v != "not installed")
    where = (f"{st['executor']}, {st.get('workers', '?')} workers"
             + (f", scheduler {st['scheduler']}" if st.get("scheduler") else ""))
    lines = ["# Benchmark results", "",
             f"Command: `{doc.get('command') or 'python -m benchmarks.run'}`  ",
             f"Campaign: {'quick' if st['quick'] else 'full'}, {doc['problems']} problems, "
             f"{st['repeat']} repeats, time limit {st['timeout']:g} s, {where}; "
             f"started {doc['started']}, took {doc['seconds']:.0f} s.  ",
             f"Machine: {m['platform']}; {m['cpu']}; {m['cores']} cores; {m['memory_gb']} GB; "
             f"{m['implementation']} {m['python']}.  ",
             f"Libraries: {libs}.", ""]
    if doc.get("peers_missing"):
        lines += ["Peers not run: " + "; ".join(f"{k} ({v})" for k, v in doc["peers_missing"].items()) + ".", ""]
    if doc.get("backends_missing"):
        lines += ["Backends not run: " + "; ".join(f"{k} ({v})" for k, v in doc["backends_missing"].items()) + ".", ""]
    lines += ["Times are medians of the wall-clock seconds of the runs that gave an answer. Ours: "
              "`planners.base.solve` on the loaded model (grounding and encoding included; for IPC "
              "STRIPS tasks reading the PDDL files too). omega: the GR(1) specification of the "
              "model, encoded and solved with its strategy. pyperplan: A* with LM-cut, parsing, "
              "grounding and searching our STRIPS export of the classical reading (or the IPC "
              "files). `× peer` is our median over the peer's (below 1: faster than the peer; `<r×`: the "
              "peer gave no answer within the time limit, so the ratio is below our median over "
              "the limit). "
              "Peak MB: the worker's peak resident memory during the run, with (+ what the run "
              "added to the worker's resident size at its start).", ""]
    summary = ratio_summary(rows)
    if summary:
        lines += ["## Ratios to the peers", "",
                  "| backend | peer | problems | geometric mean | faster on | best | worst |",
                  "|---|---|---:|---:|---:|---:|---:|"]
        lines += [f"| {s['backend']} | {s['peer']} | {s['problems']} | {_ratio(s['geomean'])} | "
                  f"{s['faster']} | {_ratio(s['best'])} | {_ratio(s['worst'])} |" for s in summary]
        lines.append("")
    head = "| problem | solver | status | length | median s | runs | peak MB |" + \
        "".join(f" × {p} |" for p in peers)
    lines += ["## Every problem and solver", "", head,
              "|---|---|---|---:|---:|---:|---:|" + "---:|" * len(peers)]
    for r in rows:
        status = r["status"] + (" ⚠ disagrees" if r.get("disagrees") and r["status"] in DECIDED else "")
        if r["status"] not in DECIDED and r["reason"]:
            status += f" ({_short(r['reason'])})"
        solver = r["solver"] + (" (peer)" if r["peer"] else "")
        length = "" if r["length"] is None else str(r["length"])
        lines.append(f"| {r['problem']} | {solver} | {status} | {length} | {_s(r['median_seconds'])} | "
                     f"{r['answered']}/{r['runs']} | {_mem(r)} |"
                     + "".join(f" {_cell(r, p)} |" for p in peers))
    return "\n".join(lines) + "\n"


def _cell(row: dict, peer: str) -> str:
    if peer in row.get("bounds", {}):
        return "<" + _ratio(row["bounds"][peer])
    return _ratio(row.get("ratios", {}).get(peer))


def _short(text: str, most: int = 60) -> str:
    text = " ".join(text.split()).replace("|", "/")
    return text if len(text) <= most else text[: most - 1] + "…"


# ---------------------------------------------------------------------------------------------
# the scaling plot

# the x axis of each family that scales (the others, such as tgrid's FAIR switch, are not drawn)
SIZE_LABELS = {"vault": "cabinets N", "grid": "grid side N (serpentine walls)",
               "obstacles": "obstacle cells", "counter": "target N",
               "chain": "steps N", "random": "variables", "crossing": "grid side N",
               "switching": "obstacle case (thesis table 4.5; 10 = both moving)"}


def scaling_plot(doc: dict[str, Any], path: Path) -> Path | None:
    """Median seconds against problem size, one panel per family with several sizes (PNG)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    series: dict[str, dict[str, list[tuple[int, float]]]] = defaultdict(lambda: defaultdict(list))
    peers = {r["solver"] for r in doc["summary"] if r["peer"]}
    for r in doc["summary"]:
        if r["kind"] != "strips" and r["median_seconds"] is not None:
            series[r["family"]][r["solver"]].append((r["size"], r["median_seconds"]))
    families = [f for f, by in series.items() if f in SIZE_LABELS
                and len({s for pts in by.values() for s, _ in pts}) >= 2]
    if not families:
        return None
    solvers = sorted({r["solver"] for r in doc["summary"]}, key=lambda n: (n in peers, n))
    palette = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    color = {name: palette[i % len(palette)] for i, name in enumerate(solvers)}  # one colour each
    cols = min(3, len(families))
    rows = math.ceil(len(families) / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 3.2 * rows), squeeze=False)
    for ax, family in zip(axes.flat, sorted(families)):
        for solver, pts in sorted(series[family].items()):
            pts.sort()
            xs, ys = zip(*pts)
            ax.plot(xs, ys, marker="o", markersize=3, linestyle="--" if solver in peers else "-",
                    color=color[solver], label=solver + (" (peer)" if solver in peers else ""))
        ax.set_yscale("log")
        ax.set_title(family)
        ax.set_xlabel(SIZE_LABELS[family])
        ax.set_ylabel("median seconds")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    for ax in list(axes.flat)[len(families):]:
        ax.set_visible(False)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


# ---------------------------------------------------------------------------------------------
# files


def write_results(doc: dict[str, Any], out_dir: Path, plot: bool = True) -> dict[str, Path]:
    """``bench-[quick-]STAMP.json``, ``latest.json``, ``latest.md`` and ``scaling.png`` in ``out_dir``."""
    out_dir.mkdir(parents=True, exist_ok=True)
    stamp = doc["started"].replace(":", "").replace("-", "").replace("+0000", "Z")
    kind = "quick-" if doc["settings"]["quick"] else ""
    paths = {"json": out_dir / f"bench-{kind}{stamp}.json", "latest_json": out_dir / "latest.json",
             "markdown": out_dir / "latest.md"}
    text = json.dumps(doc, indent=1, sort_keys=False, default=str)
    paths["json"].write_text(text + "\n", encoding="utf-8")
    paths["latest_json"].write_text(text + "\n", encoding="utf-8")
    paths["markdown"].write_text(markdown(doc), encoding="utf-8")
    if plot:
        png = scaling_plot(doc, out_dir / "scaling.png")
        if png is not None:
            paths["plot"] = png
    return paths

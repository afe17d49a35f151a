"""Start-up of a ``planners solve`` process on small files: this checkout against a baseline and Slugs, in one loop.

    python -m benchmarks.startup --baseline /tmp/base [--runs 7] [FILE ...]
    SLUGS=/path/to/slugs python -m benchmarks.startup --baseline /tmp/base

Each round runs every tool once per file as a fresh process (``planners solve FILE --backend
gr1``, the command a user types; the baseline is another checkout of the project, run by the
same interpreter with that checkout first on ``PYTHONPATH``; Slugs on the same specification:
a ``.slugsin`` file as it is, anything else compiled once beforehand by Slugs' own compiler from
our ``.structuredslugs`` export), so the load of the machine falls on all of them alike. Per
tool and file: the median of the rounds' wall seconds and of their CPU seconds (user + system
of the process and the workers it waited for, ``getrusage(RUSAGE_CHILDREN)``), and the ratio
to Slugs' wall. Every process must give the same answer as the first (realizable or not).
Results: ``benchmarks/results/startup.json``.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from .child import run_timed

ROOT = Path(__file__).resolve().parents[1]
SLUGS_EXAMPLES = ROOT.parent / "shared" / "benchmarks" / "external" / "slugs"
FILES = [SLUGS_EXAMPLES / "water_reservoir.structuredslugs", SLUGS_EXAMPLES / "networks.slugsin",
         SLUGS_EXAMPLES / "firefighting.slugsin", SLUGS_EXAMPLES / "twoDimensionalCost" / "simple1.slugsin",
         ROOT / "examples" / "vault.adl"]
RESULTS = ROOT / "benchmarks" / "results" / "startup.json"




def answer(text: str) -> str:
    """realizable / unrealizable from our output or Slugs' ``RESULT:`` line."""
    text = text.lower()
    if "specification is unrealizable" in text or "gr1: unrealizable" in text:
        return "unrealizable"
    if "specification is realizable" in text or "gr1: realizable" in text:
        return "realizable"
    return "?"


def slugs_input(path: Path, folder: Path) -> Path | None:
    """The ``.slugsin`` Slugs reads for ``path`` (None: no Slugs, or its compiler failed)."""
    from adlne.slugs.peer import compile_structured, slugs_unavailable

    if slugs_unavailable():
        return None
    if path.suffix == ".slugsin":
        return path
    from adlne.load import load_file
    from adlne.slugs import read_slugs_file, to_structuredslugs
    from adlne.translate_gr1 import to_gr1

    spec = to_gr1(load_file(path)) if path.suffix == ".adl" else read_slugs_file(path)
    sub = folder / path.stem
    sub.mkdir()
    try:
        return compile_structured(to_structuredslugs(spec), sub, 60)
    except (RuntimeError, subprocess.TimeoutExpired):
        return None


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("files", nargs="*", type=Path, default=None)
    ap.add_argument("--baseline", type=Path, help="another checkout of the project (e.g. git worktree add --detach DIR main)")
    ap.add_argument("--runs", type=int, default=7)
    ap.add_argument("--out", type=Path, default=RESULTS)
    args = ap.parse_args(argv)
    files = [f.resolve() for f in (args.files or FILES) if f.is_file()]
    if not files:
        print("no input files (../shared/benchmarks/external/slugs absent?)", file=sys.stderr)
        return 1
    ours = [sys.executable, "-m", "planners", "solve"]
    tools: dict[str, tuple[list[str], dict[str, str] | None]] = {"ours": (ours, {**os.environ, "PYTHONPATH": str(ROOT)})}
    if args.baseline is not None:
        tools["baseline"] = (ours, {**os.environ, "PYTHONPATH": str(args.baseline.resolve())})
    samples: dict[tuple[str, str], list[tuple[float, float]]] = {}
    answers: dict[tuple[str, str], set[str]] = {}
    with tempfile.TemporaryDirectory(prefix="planners-startup-") as tmp:
        slugsin = {f.name: slugs_input(f, Path(tmp)) for f in files}
        for _ in range(args.runs):
            for f in files:
                runs = [(name, cmd + [str(f), "--backend", "gr1"], env) for name, (cmd, env) in tools.items()]
                if slugsin[f.name] is not None:
                    runs.append(("slugs", [os.environ["SLUGS"], str(slugsin[f.name])], None))
                for name, cmd, env in runs:
                    done = run_timed(cmd, timeout=120, cwd=tmp, env=env or dict(os.environ))  # outside both checkouts
                    samples.setdefault((f.name, name), []).append((done.wall, done.cpu))
                    answers.setdefault((f.name, name), set()).add(answer(done.stdout + done.stderr))
    rows = []
    for f in files:
        row: dict[str, Any] = {"file": f.name}
        for name in list(tools) + ["slugs"]:
            got = samples.get((f.name, name))
            if got:
                row[name] = {"wall": round(statistics.median(w for w, _ in got), 3),
                             "cpu": round(statistics.median(c for _, c in got), 3),
                             "answers": sorted(answers[(f.name, name)])}
        rows.append(row)
    print("| file | " + " | ".join(f"{n} wall / CPU (s)" for n in list(tools) + ["slugs"]) + " | ours / Slugs wall |")
    print("|---|" + "---:|" * (len(tools) + 2))
    for row in rows:
        cells = [f"{row[n]['wall']:.3f} / {row[n]['cpu']:.3f}" if n in row else "-" for n in list(tools) + ["slugs"]]
        ratio = f"{row['ours']['wall'] / row['slugs']['wall']:.2f}" if "slugs" in row else "-"
        print(f"| {row['file']} | " + " | ".join(cells) + f" | {ratio} |")
    meta = {"ended": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()), "runs": args.runs,
            "load_average": os.getloadavg()[0], "python": platform.python_version(),
            "baseline": str(args.baseline) if args.baseline else None}
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps({"meta": meta, "rows": rows}, indent=1) + "\n", encoding="utf-8")
    mixed = [r["file"] for r in rows for n in list(tools) + ["slugs"] if n in r and len(r[n]["answers"]) != 1]
    disagree = [r["file"] for r in rows if len({a for n in list(tools) + ["slugs"] if n in r for a in r[n]["answers"]}) > 1]
    if mixed or disagree:
        print(f"answers differ: {sorted(set(mixed + disagree))}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())

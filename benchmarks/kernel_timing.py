"""What the kernel benchmarks (``fond_kernel``, ``goap_kernels``) share: the fresh-process probe,
Python against numba on the same states, and the report."""

from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path
from typing import Any, Callable, Iterable, Mapping, Sequence

ROOT = Path(__file__).resolve().parents[1]


def startup(probe: str) -> dict:
    """CPU seconds of the one-off steps ``probe`` prints as JSON, in a fresh interpreter."""
    out = subprocess.run([sys.executable, "-c", probe], cwd=ROOT, capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def python_against_numba(row: dict, label: str, evaluate: Mapping[str, Callable[[Any], Any]],
                         states: Sequence[Any], name: str) -> None:
    """Time each of ``evaluate`` ('python', 'numba') on ``states`` into ``row`` (µs per state, the
    speed-up), after checking that both give the same answers."""
    answers = {}
    for tag, fn in evaluate.items():
        t = time.process_time()
        answers[tag] = [fn(s) for s in states]
        row[f"{label}_{tag}_us"] = round((time.process_time() - t) / len(states) * 1e6, 1)
    assert answers["python"] == answers["numba"], name
    row[f"{label}_speedup"] = round(row[f"{label}_python_us"] / row[f"{label}_numba_us"], 1)


def report(probe: str, names: Iterable[str], per: Callable[[str], dict], key: str, results: Path) -> None:
    """Print the fresh-process costs and one row per name, and write them to ``results``."""
    once = startup(probe)
    print("fresh process, CPU s: " + ", ".join(f"{k} {v:.3f}" for k, v in once.items()), flush=True)
    rows = []
    for name in names:
        rows.append(per(name))
        print(rows[-1], flush=True)
    results.parent.mkdir(parents=True, exist_ok=True)
    results.write_text(json.dumps({"startup": once, key: rows}, indent=1) + "\n", encoding="utf-8")

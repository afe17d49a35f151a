"""``goap`` at scale on generated inputs, against another tree's ``goap`` and Fast Downward.

    python -m benchmarks.goap_scale --base /tmp/base-goap [--vault 50,100,200,500]
                                    [--gripper 4,6,8] [--timeout 60] [--out PATH]

Families, made by this module (nothing read from ``../shared``):

- the vault (``examples/vault.adl -D N=n``: 2n+4 actions, each ``moveTo`` leaves the n other
  cabinets, so n^2 delete effects; the optimal plan has 2n+3 steps). Ours run the command a
  user types, ``python -m planners solve examples/vault.adl -D N=n --backend goap --json
  --timeout T`` (loading and grounding count); Fast Downward runs ``astar(lmcut())`` on the
  PDDL that ``planners export ... --to pddl`` writes (the same grounded task), translator
  included.
- gripper with b balls (the IPC domain, written here; problem ``gripper-b``: every ball from
  room a to room b, optimal length 6*floor(b/2) + 4*(b mod 2) - 1), all three
  planners on the same PDDL files (``benchmarks.classical_bench.run_one``).

Every planner runs in its own process, one at a time, in an order rotated per task; CPU seconds
are the child's (``RUSAGE_CHILDREN``), wall seconds around it. Printed as a table with the ratio
of this tree's CPU to the base's and to Fast Downward's (below 1: this tree is faster), written to
``--out`` (``.json`` and ``.md``).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from planners.testing.pddl_families import gripper_optimum, write_gripper

from . import fast_downward
from .child import checkout_env, children_cpu, measured, run_timed
from .classical_bench import run_order, run_one

ROOT = Path(__file__).resolve().parents[1]
VAULT = ROOT / "examples" / "vault.adl"
RESULTS = ROOT / "benchmarks" / "results"





def solve_vault(n: int, tree: str | None, timeout: float) -> dict:
    """``planners solve examples/vault.adl -D N=n --backend goap --json`` from ``tree`` (None:
    this one): status, cost, expansions, evaluations, CPU and wall seconds."""
    cmd = [sys.executable, "-m", "planners", "solve", str(VAULT), "-D", f"N={n}", "--backend",
           "goap", "--json", "--timeout", f"{timeout:g}"]
    env = checkout_env(tree, PYTHONHASHSEED="0")
    before, t0 = children_cpu(), time.perf_counter()
    try:
        proc = run_timed(cmd, timeout=timeout + 30, cwd=tree or ROOT, env=env)
        try:
            data = json.loads(proc.stdout)
        except json.JSONDecodeError:
            data = {"status": "error", "details": {"reason": (proc.stderr or proc.stdout)[-300:]}}
    except subprocess.TimeoutExpired:
        data = {"status": "timeout", "details": {}}
    details = data.get("details") or {}
    out = {"status": data.get("status"), "cost": data.get("cost"), "length": data.get("length"),
           "expansions": details.get("expansions"), "evaluated": details.get("evaluated"),
           "wall": time.perf_counter() - t0, "cpu": children_cpu() - before}
    if out["status"] == "plan" and out["wall"] > timeout:
        out["status"] = "timeout"
    return out


def vault_pddl(n: int, folder: Path) -> tuple[Path, Path]:
    """The vault's PDDL export (``planners export examples/vault.adl -D N=n --to pddl``)."""
    from adlne.load import load_file
    from adlne.pddl.export import export_pddl

    return export_pddl(load_file(VAULT, {"N": n}), folder / f"vault{n}")


def fd_vault(n: int, folder: Path, timeout: float) -> dict:
    """Fast Downward's A* with LM-cut on the vault's PDDL export."""
    domain, problem = vault_pddl(n, folder)
    r, wall, cpu = measured(lambda: fast_downward.run(domain, problem, "astar(lmcut())", timeout))
    return {"status": r.status, "cost": r.cost, "length": r.length, "expansions": r.expansions,
            "wall": wall, "cpu": cpu}


def measure(vault: list[int], gripper: list[int], base: str, timeout: float) -> list[dict]:
    """One row per task: every planner's outcome (``goap``, ``base``, ``fd``)."""
    rows: list[dict] = []
    planners = ["goap", "base", "fd"]
    with tempfile.TemporaryDirectory(prefix="goap-scale-") as scratch:
        folder = Path(scratch)
        tasks = [("vault", n, 2 * n + 3) for n in vault] + [("gripper", b, gripper_optimum(b))
                                                             for b in gripper]
        for i, (family, size, optimum) in enumerate(tasks):
            row: dict = {"family": family, "size": size, "optimum": optimum}
            if family == "gripper":
                d, p = write_gripper(folder, size)
                task = {"domain": d, "problem": p, "fd_search": "astar(lmcut())"}
            for planner in run_order(planners, i):
                if family == "vault":
                    row[planner] = (fd_vault(size, folder, timeout) if planner == "fd" else
                                    solve_vault(size, base if planner == "base" else None, timeout))
                else:
                    name = {"goap": "goap", "base": f"goap@{base}", "fd": "fd"}[planner]
                    row[planner] = run_one(name, task, timeout)
            rows.append(row)
            print(_line(row), flush=True)
    return rows


def _cell(r: dict, optimum: int) -> str:
    if r["status"] != "plan":
        return f"{r['status']} ({r['cpu']:.2f} / {r['wall']:.2f})"
    mark = "" if r.get("cost") == optimum or r.get("length") == optimum else " NOT OPTIMAL"
    return f"{r['cpu']:.2f} / {r['wall']:.2f}{mark}"


def _ratio(a: dict, b: dict) -> str:
    """``a``'s CPU over ``b``'s; against a ``b`` that found no plan, an upper bound from the
    larger of its CPU and wall seconds (a stopped Fast Downward's search is not counted in
    ``RUSAGE_CHILDREN``: its driver is killed before the search process is waited for)."""
    if a["status"] == "plan" and b["status"] == "plan" and b["cpu"] > 0:
        return f"{a['cpu'] / b['cpu']:.3f}"
    if a["status"] == "plan":
        return f"< {a['cpu'] / max(b['cpu'], b['wall'], 1e-9):.3f} ({b['status']})"
    return "-"


def _line(row: dict) -> str:
    return (f"| {row['family']} | {row['size']} | {row['optimum']} | {_cell(row['goap'], row['optimum'])} | "
            f"{row['goap'].get('expansions')} / {row['goap'].get('evaluated', '-')} | "
            f"{_cell(row['base'], row['optimum'])} | {row['base'].get('expansions')} / "
            f"{row['base'].get('evaluated', '-')} | {_cell(row['fd'], row['optimum'])} | "
            f"{row['fd'].get('expansions')} | {_ratio(row['goap'], row['base'])} | "
            f"{_ratio(row['goap'], row['fd'])} |")


HEADER = ("| family | size | optimal length | goap CPU / wall s | goap expansions / evaluations | "
          "base CPU / wall s | base expansions / evaluations | FD CPU / wall s | FD expansions | "
          "goap / base CPU | goap / FD CPU |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")


def render(path: Path) -> str:
    """The table of a results file written by ``main`` (``.json``), as ``main`` writes it."""
    data = json.loads(path.read_text(encoding="utf-8"))
    return f"`{data['command']}`\n\n{HEADER}\n" + "\n".join(map(_line, data["rows"])) + "\n"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--base", required=True, help="a source tree of the baseline (git archive REV)")
    ap.add_argument("--vault", default="50,100,200,500")
    ap.add_argument("--gripper", default="4,6,8")
    ap.add_argument("--timeout", type=float, default=60.0)
    ap.add_argument("--out", default=str(RESULTS / "goap_scale"))
    args = ap.parse_args()
    sizes = (lambda text: [int(x) for x in text.split(",") if x])
    print(HEADER, flush=True)
    rows = measure(sizes(args.vault), sizes(args.gripper), args.base, args.timeout)
    command = "python -m benchmarks.goap_scale " + " ".join(sys.argv[1:])
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.with_suffix(".json").write_text(json.dumps({"command": command, "timeout": args.timeout,
                                                    "rows": rows}, indent=1, default=str), encoding="utf-8")
    out.with_suffix(".md").write_text(render(out.with_suffix(".json")), encoding="utf-8")


if __name__ == "__main__":
    main()

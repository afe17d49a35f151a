"""``planners bench fond DIR``: the FOND suite campaign, beside the published coverage of PRP and others.

``DIR`` has the layout of ``../shared/benchmarks/external/fond-suite/``: one folder per domain,
``domain.pddl`` (or ``dNN.pddl`` paired with ``pNN.pddl``) and ``pNN.pddl``, and ``labels.csv``
(``domain, instance, known, PRP, PAL, FSAT-GL, ASP1-fsat, ...``). Every instance runs in its own
worker process (``planners.runner``, the machinery of ``planners solve``) under the time limit
(loading, grounding and search together) and a memory limit; the gr1 backend's FOND engine
answers, and every policy it returns is written as JSON and checked by the independent judge
(``planners.policy_check``, on the reference semantics) after the limit, with a budget of its own.

The table has, per domain: instances, solved here (a policy the judge accepts), proven
unsolvable here, time, policy size, and the published coverage of PRP, Paladinus, FOND-SAT and
CFOND-ASP (``labels.csv``, 4-hour limit). An answer against ``known`` (a policy where it is
``not-SC``, ``unrealizable`` where it is ``SC``) or a policy the judge rejects is an error, listed.
"""

from __future__ import annotations

import csv
import json
import os
import platform
import tempfile
import time
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path
from typing import Any, Callable

PEERS = (("PRP", "PRP"), ("PAL", "Paladinus"), ("FSAT-GL", "FOND-SAT"), ("ASP1-fsat", "CFOND-ASP"))
RESULTS = Path(__file__).resolve().parent / "results"


@dataclass(frozen=True)
class Instance:
    """One instance of the suite with its labels."""

    domain: str
    number: str
    domain_file: Path
    problem_file: Path
    labels: dict[str, str]

    @property
    def name(self) -> str:
        return f"{self.domain}/{self.problem_file.stem}"


def _number(text: str) -> int | None:
    digits = "".join(ch for ch in text if ch.isdigit())
    return int(digits) if digits else None


def instances(root: Path, domains: tuple[str, ...] = (), every: int = 1) -> list[Instance]:
    """Every instance of ``root`` that ``labels.csv`` lists, in its order (``ValueError`` on a bad layout).

    ``every``: only the first, the ``every + 1``-th, ... instance of each domain (a quick round
    over a sample of every domain).
    """
    if every < 1:
        raise ValueError(f"every={every}: expected a positive number of instances")
    seen: dict[str, int] = {}
    labels = root / "labels.csv"
    if not labels.is_file():
        raise ValueError(f"{root}: no labels.csv (expected the layout of the FOND suite)")
    out = []
    with labels.open(encoding="utf-8") as f:
        for row in csv.DictReader(f):
            dom = row["domain"]
            if domains and dom not in domains:
                continue
            seen[dom] = seen.get(dom, -1) + 1
            if seen[dom] % every:
                continue
            folder = root / dom
            want = _number(row["instance"])
            problems = {_number(p.stem[1:]): p for p in folder.glob("p*.pddl")}
            problem = problems.get(want)
            if problem is None:
                raise ValueError(f"{labels}: {dom} instance {row['instance']}: no p{row['instance']}.pddl in {folder}")
            domain_file = folder / "domain.pddl"
            if not domain_file.is_file():
                domain_file = folder / f"d{problem.stem[1:]}.pddl"
            if not domain_file.is_file():
                raise ValueError(f"{folder}: neither domain.pddl nor {domain_file.name}")
            out.append(Instance(dom, row["instance"], domain_file, problem, dict(row)))
    return out


# --- one instance, in a worker ------------------------------------------------------------------------
def run_instance(domain: str, problem: str, timeout: float, solution: str, check_seconds: float,
                 progress: Callable[..., None] | None = None) -> dict[str, Any]:
    """Load, solve (gr1's FOND engine) and check the policy; the record of the run."""
    from adlne.errors import LoadError, TimeLimitExceeded
    from adlne.limits import Deadline
    from adlne.pddl import load_pddl
    from planners.base import solve
    from planners.policy_check import check_policy, read_policy_file
    from planners.registry import get

    start = time.perf_counter()
    deadline = Deadline(timeout)
    rec: dict[str, Any] = {"worker": f"{platform.node()}:{os.getpid()}"}
    try:
        model = load_pddl(domain, problem, deadline)
        deadline.check("loading")
    except LoadError as exc:
        return {**rec, "status": "error", "seconds": time.perf_counter() - start,
                "reason": exc.diagnostics[0].format()}
    except TimeLimitExceeded as exc:
        return {**rec, "status": "timeout", "seconds": time.perf_counter() - start, "reason": str(exc)}
    rec["load_seconds"] = round(time.perf_counter() - start, 3)
    with tempfile.TemporaryDirectory(prefix="fond-bench-") as tmp:
        path = str(Path(tmp) / "policy.json")
        r = solve(get("gr1"), model, {"solution": solution, "policy": path}, deadline)
        rec.update(status=r.status.value, seconds=round(time.perf_counter() - start, 3),
                   reason=str(r.details.get("reason", "")), engine=r.details.get("engine", "bdd game"),
                   policy_size=r.details.get("policy_size"), policy_nodes=r.details.get("policy_nodes"),
                   phase=r.details.get("phase"), search=r.details.get("search"))
        if r.status.value == "realizable" and Path(path).is_file():
            t = time.perf_counter()
            try:
                rules, kind = read_policy_file(path, model)
                verdict = check_policy(model, rules, kind, Deadline(check_seconds))
                rec["valid"] = verdict.valid
                rec["check_reason"] = verdict.reason
            except TimeLimitExceeded:
                rec["valid"] = None
                rec["check_reason"] = f"the check did not finish within {check_seconds:g} s"
            rec["check_seconds"] = round(time.perf_counter() - t, 3)
    return rec


# --- the campaign -------------------------------------------------------------------------------------
def run_campaign(root: Path, timeout: float, jobs: int, memory_mb: int | None, solution: str = "strong-cyclic",
                 domains: tuple[str, ...] = (), check_seconds: float | None = None,
                 progress: Callable[[int, int, Instance, dict], None] | None = None,
                 journal: Path | None = None, every: int = 1) -> dict[str, Any]:
    """Run every instance (``every``: one in so many per domain); the campaign's document (records and summary).

    ``journal``: each record is appended there (one JSON object per line) as it arrives, so an
    interrupted campaign keeps what it has done.
    """
    from planners.backends.gr1.fond.compiled import warm_kernel
    from planners.backends.gr1.fond.ranks import warm_ranks_kernel
    from planners.runner import Event, Task, run_tasks

    warm_kernel()    # the FF kernel's one-off compilation, before the workers (not in any instance's time)
    warm_ranks_kernel()   # and the fixpoint's
    todo = instances(root, domains, every)
    check = check_seconds if check_seconds is not None else max(30.0, timeout)
    by_key = {f"fond:{i}": inst for i, inst in enumerate(todo)}
    tasks = [Task(key, run_instance, (str(inst.domain_file), str(inst.problem_file), timeout, solution, check),
                  timeout + check + 5.0, memory_mb) for key, inst in by_key.items()]
    records: dict[str, dict] = {}
    started = datetime.now(timezone.utc)
    done = 0

    def on_event(e: Event) -> None:
        nonlocal done
        if e.kind != "done" or e.outcome is None:
            return
        inst = by_key[e.key]
        out = e.outcome
        if out.ok:
            rec = dict(out.value)
        else:
            status = {"timeout": "timeout", "memory": "memout"}.get(str(out.failure.value), "error")
            rec = {"status": status, "seconds": round(out.seconds, 3), "reason": out.reason.split("\n", 1)[0]}
        if rec["status"] == "realizable" and rec.get("seconds", 0) > timeout:
            rec["status"], rec["reason"] = "timeout", f"answered after the limit ({rec['seconds']:.1f} s)"
        rec.update(domain=inst.domain, instance=inst.number, problem=str(inst.problem_file),
                   known=inst.labels.get("known", ""))
        records[e.key] = rec
        if journal is not None:
            with journal.open("a", encoding="utf-8") as f:
                f.write(json.dumps(rec) + "\n")
        done += 1
        if progress is not None:
            progress(done, len(tasks), inst, rec)

    run_tasks(tasks, jobs, on_event)
    rows = [records[k] for k in by_key]
    return {"campaign": "fond", "root": str(root), "solution": solution, "timeout": timeout, "jobs": jobs,
            "every": every,
            "memory_mb": memory_mb, "started": started.isoformat(timespec="seconds"),
            "finished": datetime.now(timezone.utc).isoformat(timespec="seconds"),
            "machine": {"node": platform.node(), "cpus": os.cpu_count(), "python": platform.python_version()},
            "records": rows, "summary": summarise(rows, todo), "errors": errors(rows)}


def errors(rows: list[dict]) -> list[str]:
    """Every answer against ``known`` and every policy the judge rejected."""
    out = []
    for r in rows:
        where = f"{r['domain']} {r['instance']}"
        if r["status"] == "realizable" and r.get("known") == "not-SC":
            out.append(f"{where}: a policy, but known is not-SC")
        if r["status"] == "unrealizable" and r.get("known") == "SC":
            out.append(f"{where}: unrealizable, but known is SC")
        if r["status"] == "realizable" and r.get("valid") is False:
            out.append(f"{where}: the judge rejects the policy: {r.get('check_reason', '')}")
        if r["status"] == "realizable" and r.get("valid") is None:
            out.append(f"{where}: the policy was not checked: {r.get('check_reason', 'not written')}")
        if r["status"] == "error":
            out.append(f"{where}: error: {r.get('reason', '')}")
    return out


def summarise(rows: list[dict], todo: list[Instance]) -> list[dict]:
    """One row per domain, then the total."""
    labels = {(i.domain, i.number): i.labels for i in todo}
    doms = list(dict.fromkeys(r["domain"] for r in rows))
    out = [_summary(d, [r for r in rows if r["domain"] == d], labels) for d in doms]
    out.append(_summary("total", rows, labels))
    return out


def _summary(name: str, rows: list[dict], labels: dict) -> dict:
    solved = [r for r in rows if r["status"] == "realizable" and r.get("valid")]
    sizes = [r["policy_size"] for r in solved if r.get("policy_size") is not None]
    peer = {label: sum(1 for r in rows if labels[(r["domain"], r["instance"])].get(col) == "solved")
            for col, label in PEERS}
    return {"domain": name, "instances": len(rows), "SC": sum(1 for r in rows if r.get("known") == "SC"),
            "not_SC": sum(1 for r in rows if r.get("known") == "not-SC"), "solved": len(solved),
            "unsolvable": sum(1 for r in rows if r["status"] == "unrealizable"),
            "timeout": sum(1 for r in rows if r["status"] in ("timeout", "memout")),
            "gave_up": sum(1 for r in rows if r["status"] not in ("realizable", "unrealizable", "timeout", "memout")),
            "seconds": round(sum(r.get("seconds", 0.0) for r in rows if r["status"] in ("realizable", "unrealizable")), 1),
            "by_phase": {p: sum(1 for r in rows if r["status"] in ("realizable", "unrealizable") and r.get("phase") == p)
                         for p in ("blind", "heuristic")},
            "mean_policy": round(sum(sizes) / len(sizes), 1) if sizes else None, **peer}


def markdown(doc: dict[str, Any], command: str) -> str:
    """The campaign's table, its command and its errors."""
    peers = [label for _, label in PEERS]
    head = ["domain", "instances", "SC / not-SC", "solved here", "proven unsolvable here", "timeout/memout",
            "gave up (unknown, unsupported, error)",
            "time (s)", "mean policy size", "answered by: whole graph / heuristic"] + [f"{p} (4 h)" for p in peers]
    lines = [f"`{command}` ({doc['solution']}, {doc['timeout']:g} s per instance, {doc['jobs']} workers, "
             f"{doc['started']} to {doc['finished']})", "",
             "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for s in doc["summary"]:
        cells = [s["domain"], s["instances"], f"{s['SC']} / {s['not_SC']}", s["solved"], s["unsolvable"],
                 s["timeout"], s.get("gave_up", "-"), s["seconds"], s["mean_policy"] if s["mean_policy"] is not None else "-",
                 f"{s['by_phase']['blind']} / {s['by_phase']['heuristic']}" if "by_phase" in s else "-"]
        cells += [s[p] for p in peers]
        if s["domain"] == "total":
            cells = [f"**{c}**" for c in cells]
        lines.append("| " + " | ".join(str(c) for c in cells) + " |")
    lines.append("")
    errs = doc["errors"]
    lines.append(f"Errors (answers against `known`, rejected or unchecked policies): {len(errs) or 'none'}")
    lines += [f"- {e}" for e in errs]
    return "\n".join(lines) + "\n"


def write(doc: dict[str, Any], out_dir: Path, command: str) -> dict[str, Path]:
    """``fond.json`` and ``fond.md`` in ``out_dir``."""
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = {"json": out_dir / "fond.json", "table": out_dir / "fond.md"}
    paths["json"].write_text(json.dumps({**doc, "command": command}, indent=1) + "\n", encoding="utf-8")
    paths["table"].write_text(markdown(doc, command), encoding="utf-8")
    return paths



def main() -> None:
    """``python -m benchmarks.fond_bench FOND.json``: the table of a campaign's JSON again (the current columns)."""
    import sys

    path = Path(sys.argv[1])
    doc = json.loads(path.read_text(encoding="utf-8"))
    rows = doc["records"]
    root = Path(doc["root"])
    doc["summary"] = summarise(rows, instances(root) if root.is_dir() else [])
    doc["errors"] = errors(rows)
    sys.stdout.write(markdown(doc, doc.get("command", "")))


if __name__ == "__main__":
    main()

"""What a ``planners solve`` process loads and how it ends (issue 17, start fast): behaviour, not time.

Each test runs a fresh interpreter: the modules a command imports are only seen from outside.
The measurements themselves are ``python -m benchmarks.startup`` (README, gr1 section).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from importlib.metadata import distribution
from pathlib import Path

import pytest

from planners import registry
from planners.registry import BUILTIN, GROUP, registered
from tests.helpers import SMALL_SLUGSIN

ROOT = Path(__file__).resolve().parents[1]
VAULT = ROOT / "examples" / "vault.adl"


SMALL_STRUCTURED = """[INPUT]
req
level:0...3

[OUTPUT]
grant

[ENV_LIVENESS]
req

[SYS_TRANS]
req' & level' > 1 -> grant'

[SYS_LIVENESS]
grant
"""

#: Not needed to solve a game with gr1 (numpy: the explicit automaton's arrays, only on request).
NOT_ON_THE_GR1_PATH = ("numpy", "rich", "z3", "pysat", "numba", "matplotlib", "hypothesis", "comparisons",
                       "benchmarks", "importlib.metadata", "planners.backends.sat", "planners.backends.goap",
                       "multiprocessing",   # workers by os.fork (planners.runner._Fork)
                       "click", "planners.cli")   # a plain solve's command line: planners.lean

# A command run with a hook: the parent's modules when it exits (``exit_now`` runs the exit
# functions) and each worker's when its body returns, one JSON line each, into a file.
HOOK = """
import atexit, json, sys
out = sys.argv.pop(1)
def dump(who):
    nx = sys.modules.get("networkx")
    with open(out, "a") as f:
        f.write(json.dumps({"who": who, "modules": sorted(sys.modules),
                            "networkx": None if nx is None else type(nx).__name__}) + "\\n")
atexit.register(dump, "parent")
import planners.runner as runner
body = runner._child
def child(*a, **k):
    try:
        return body(*a, **k)
    finally:
        dump("worker")
runner._child = child
from planners.lean import run
run(sys.argv[1:])
"""


def run_hooked(tmp_path: Path, *args: str, env: dict[str, str] | None = None
               ) -> tuple[subprocess.CompletedProcess[str], list[dict]]:
    """``planners ARGS`` under the hook: the process and what each of its processes had imported."""
    out = tmp_path / "modules.jsonl"
    out.unlink(missing_ok=True)
    proc = subprocess.run([sys.executable, "-c", HOOK, str(out), *args], capture_output=True, text=True,
                          timeout=120, cwd=str(tmp_path), env=env)
    seen = [json.loads(line) for line in out.read_text().splitlines()] if out.is_file() else []
    return proc, seen


def loaded(seen: list[dict], name: str) -> list[str]:
    """Which processes imported ``name`` (or a submodule of it)."""
    return [s["who"] for s in seen if any(m == name or m.startswith(name + ".") for m in s["modules"])]


def test_builtin_backends_are_the_entry_points_of_pyproject() -> None:
    ours = {ep.name: ep.value for ep in distribution("planners").entry_points if ep.group == GROUP}
    assert BUILTIN == ours
    found = registered()
    assert {n: (r.value, r.distribution) for n, r in found.items() if n in BUILTIN} == \
        {n: (v, "planners") for n, v in BUILTIN.items()}


def test_a_plugin_does_not_shadow_a_builtin_name(monkeypatch, caplog) -> None:
    class EP:
        name, value, group = "gr1", "elsewhere:Other", GROUP

        class dist:
            name = "other-dist"

    monkeypatch.setattr(registry, "entry_points", lambda group: [EP()])
    found = registered()
    assert found["gr1"].value == BUILTIN["gr1"] and found["gr1"].distribution == "planners"
    assert "backend gr1 from other-dist shadowed by planners" in caplog.text
    assert registry.get("gr1").name == "gr1"


def test_getting_a_builtin_backend_reads_no_entry_points() -> None:
    code = ("import sys; from planners.registry import get; b = get('gr1'); "
            "print(b.name, 'importlib.metadata' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60, cwd=str(ROOT))
    assert out.stdout.split() == ["gr1", "False"], out.stderr


@pytest.mark.parametrize("form", ["slugsin", "structuredslugs"])
def test_solve_on_a_slugs_file_imports_only_what_gr1_needs(tmp_path: Path, form: str) -> None:
    spec = tmp_path / f"small.{form}"
    spec.write_text(SMALL_SLUGSIN if form == "slugsin" else SMALL_STRUCTURED)
    env = {**os.environ, "PLANNERS_CACHE": str(tmp_path / "cache")}
    first, seen = run_hooked(tmp_path, "solve", str(spec), "--backend", "gr1", "--json", env=env)
    assert first.returncode == 0, first.stderr
    # the first run makes lark's standalone module of the infix grammar (importing lark, once)
    assert loaded(seen, "lark") == ([] if form == "slugsin" else ["worker", "worker"])
    proc, seen = run_hooked(tmp_path, "solve", str(spec), "--backend", "gr1", "--json", env=env)
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout)["status"] == "realizable"
    # the parent, the input's worker and the worker of the assumption checks (ENV_LIVENESS)
    assert [s["who"] for s in seen] == ["worker", "worker", "parent"]
    for name in NOT_ON_THE_GR1_PATH + ("lark",):
        assert loaded(seen, name) == [], name
    assert loaded(seen, "_planners_lalr_structuredslugs") == ([] if form == "slugsin" else ["worker", "worker"])
    assert loaded(seen, "dd.cudd") == ["worker", "worker"]
    assert all(s["networkx"] in (None, "_LazyModule") for s in seen)   # given to dd, never loaded
    # adlne.slugs loads its modules on first use: a solve writes no .structuredslugs, and a
    # .slugsin file needs no infix reader
    assert loaded(seen, "adlne.slugs.structured_writer") == []
    # nor the ADLnE model's classes (adlne.pos holds the places; adlne gives the model's names lazily)
    assert loaded(seen, "adlne.model") == [] and loaded(seen, "adlne.translate_gr1") != []
    assert loaded(seen, "adlne.slugs.structured_reader") == ([] if form == "slugsin" else ["worker", "worker"])


def test_gr1_on_an_adl_problem_imports_no_other_backend(tmp_path: Path) -> None:
    env = {**os.environ, "PLANNERS_CACHE": str(tmp_path / "cache")}
    first, seen = run_hooked(tmp_path, "solve", str(VAULT), "-D", "N=2", "--backend", "gr1", "--json", env=env)
    # a well-formed file is read by adlne.fastparse: not even the first run imports lark
    assert first.returncode == 0 and loaded(seen, "lark") == [], first.stderr
    proc, seen = run_hooked(tmp_path, "solve", str(VAULT), "-D", "N=2", "--backend", "gr1", "--json", env=env)
    assert proc.returncode == 0, proc.stderr
    record = json.loads(proc.stdout)
    assert (record["backend"], record["status"]) == ("gr1", "realizable")
    assert record["plan"] == json.loads(first.stdout)["plan"]          # the same answer either way
    for name in NOT_ON_THE_GR1_PATH + ("lark", "importlib.resources", "hashlib"):
        assert loaded(seen, name) == [], name


EXIT = """
import atexit, sys, threading, time
from planners.cli import exit_now
atexit.register(lambda: print("exit function ran", flush=True))
mode = sys.argv[1]
print("out", end="")
sys.stderr.write("err")
if mode == "thread":
    threading.Thread(target=lambda: (time.sleep(0.2), print(" thread done", end=""))).start()
exit_now({"int": 3, "none": None, "text": "a message", "thread": 4}[mode])
"""


@pytest.mark.parametrize("mode, code, out, err", [
    ("int", 3, "outexit function ran\n", "err"),
    ("none", 0, "outexit function ran\n", "err"),
    ("text", 1, "outexit function ran\n", "erra message\n"),       # sys.exit's way: the message, status 1
    ("thread", 4, "out thread doneexit function ran\n", "err"),    # a running thread is waited for
])
def test_exit_now_ends_as_sys_exit_does(mode: str, code: int, out: str, err: str) -> None:
    proc = subprocess.run([sys.executable, "-c", EXIT, mode], capture_output=True, text=True, timeout=60,
                          cwd=str(ROOT))
    assert (proc.returncode, proc.stdout, proc.stderr) == (code, out, err)


def test_python_m_planners_keeps_exit_codes_and_output(tmp_path: Path) -> None:
    spec = tmp_path / "small.slugsin"
    spec.write_text(SMALL_SLUGSIN)
    ok = subprocess.run([sys.executable, "-m", "planners", "solve", str(spec)], capture_output=True, text=True,
                        timeout=60, cwd=str(tmp_path))
    assert ok.returncode == 0 and ok.stdout.startswith(f"{spec}: gr1: realizable"), ok.stderr
    bad = subprocess.run([sys.executable, "-m", "planners", "solve", str(tmp_path / "absent.adl")],
                         capture_output=True, text=True, timeout=60, cwd=str(tmp_path))
    assert bad.returncode == 33 and "absent.adl" in bad.stderr and "Traceback" not in bad.stderr


def test_workers_by_fork_and_by_spawn_give_the_same_outcomes() -> None:
    """The fork workers (``runner._Fork``, no multiprocessing) and multiprocessing's spawn: same values and failures."""
    from planners.runner import Failure, Task, run_tasks
    from tests import compare_helpers as h

    for method in ("fork", "spawn"):
        events: list[str] = []
        tasks = [Task("two", h.double, (4,)), Task("dies", h.exit_one), Task("slow", h.sleep_forever, timeout=0.5)]
        out = run_tasks(tasks, on_event=lambda e: events.append(e.kind), start_method=method)
        assert out["two"].value == 8 and events.count("progress") == 3, method
        assert (out["dies"].failure, out["dies"].exitcode) == (Failure.CRASH, 1), method
        assert out["slow"].failure is Failure.TIMEOUT, method

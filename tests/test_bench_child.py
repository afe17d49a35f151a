"""benchmarks/child.py: the A/B benchmarks' child processes (a checkout first on the path, timed)."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

from benchmarks.child import checkout_env, measured, run_timed, run_worker


def test_run_timed_gives_output_exit_code_and_the_child_s_cpu() -> None:
    done = run_timed([sys.executable, "-c",
                      "import sys, time\nt = time.process_time()\nwhile time.process_time() - t < 0.2: pass\n"
                      "print('out'); sys.stderr.write('err'); sys.exit(3)"])
    assert (done.stdout, done.stderr, done.returncode) == ("out\n", "err", 3)
    assert done.cpu >= 0.15 and done.wall >= done.cpu * 0.5


def test_a_checkout_comes_first_on_the_path_and_runs_outside_the_project(tmp_path: Path) -> None:
    (tmp_path / "marker_module.py").write_text("WHERE = 'the checkout'\n")
    done = run_timed([sys.executable, "-c", "import os, marker_module; print(marker_module.WHERE, os.getcwd(), sep='|')"],
                     checkout=tmp_path)
    where, cwd = done.stdout.strip().split("|")
    assert where == "the checkout" and not cwd.startswith(str(Path(__file__).resolve().parents[1]))
    assert checkout_env(tmp_path)["PYTHONPATH"].split(":")[0] == str(tmp_path)


def test_run_worker_returns_the_function_s_json_and_stops_on_its_error(tmp_path: Path) -> None:
    script = tmp_path / "bench_script.py"
    script.write_text("import sys\ndef stages(a, b):\n    return {'sum': a + b, 'path0': sys.path[0]}\n"
                      "def broken():\n    raise ValueError('no')\n")
    assert run_worker(tmp_path, script, "stages", 2, 5) == {"sum": 7, "path0": str(tmp_path)}
    with pytest.raises(SystemExit, match="ValueError: no"):
        run_worker(tmp_path, script, "broken")


def test_measured_counts_the_children_it_waited_for() -> None:
    value, wall, cpu = measured(lambda: run_timed([sys.executable, "-c",
                                                   "import time\nt = time.process_time()\n"
                                                   "while time.process_time() - t < 0.2: pass"]).returncode)
    assert value == 0 and cpu >= 0.15 and wall >= 0.15

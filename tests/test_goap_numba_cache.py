"""The search kernel's entry points read numba's cache through ``numba_cache.LeanCache``: the
compile result it loads runs and gives the kernel's answer, and a fresh process that loads the
cached kernel does not import the registries numba's full target refresh installs."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from planners.backends.goap import search_kernel
from planners.backends.goap.bitset import BitTask
from planners.backends.goap.numba_cache import LeanCache
from planners.backends.goap.search import kernel_best_first
from planners.backends.goap.search_kernel import KernelSearch
from tests.test_goap import random_task

ROOT = Path(__file__).resolve().parents[1]

CHILD = r"""
import json, sys
from planners.backends.goap.bitset import BitTask
from planners.backends.goap.search import kernel_best_first
from planners.backends.goap.search_kernel import KernelSearch, run
from tests.test_goap import random_task
out = kernel_best_first(KernelSearch(BitTask.of(random_task(3)), "lmcut"))
print(json.dumps({"cost": out.cost, "hits": sum(run.stats.cache_hits.values()),
                  "linalg": "numba.np.linalg" in sys.modules}))
"""


def test_the_entry_points_read_the_cache_leanly():
    assert type(search_kernel.run._cache) is LeanCache
    assert type(search_kernel._evaluate._cache) is LeanCache


def test_the_lean_load_gives_a_kernel_that_runs():
    bt = BitTask.of(random_task(3))
    expected = kernel_best_first(KernelSearch(bt, "lmcut"))     # compiled and cached if it was not
    run = search_kernel.run
    cres = LeanCache(run.py_func).load_overload(run.signatures[0], run.targetctx)
    assert cres is not None
    ks = KernelSearch(bt, "lmcut")
    original = search_kernel.run
    search_kernel.run = cres.entry_point
    try:
        again = kernel_best_first(ks)
    finally:
        search_kernel.run = original
    assert (again.status, again.ops, again.cost) == (expected.status, expected.ops, expected.cost)
    assert expected.status == "plan" or expected.status == "no_plan"


def test_a_fresh_process_loads_the_cached_kernel_without_the_full_refresh():
    bt = BitTask.of(random_task(3))
    expected = kernel_best_first(KernelSearch(bt, "lmcut"))     # the cache holds the kernel now
    proc = subprocess.run([sys.executable, "-c", CHILD], cwd=ROOT, capture_output=True, text=True,
                          check=True)
    out = json.loads(proc.stdout.strip().splitlines()[-1])
    assert out == {"cost": expected.cost, "hits": 1, "linalg": False}

"""Regression: ``sat`` writes the same clauses in the same order under every hash seed.

The encoding iterated the frozensets of ground operators (preconditions, effects, groups), whose
order follows the hash seed of the process; the solver then searched another way, and
``steps=exists`` on gripper/task05 found a plan at horizon 40 under ``PYTHONHASHSEED=18`` where
it finds one at 28 under seed 0 (a failure of ``test_sat_steps`` seen in the full suite).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

from tests.helpers import SHARED, requires_shared

SCRIPT = """
import json, sys
from adlne.pddl import load_pddl
from planners.base import solve
from planners.registry import get
m = load_pddl(sys.argv[1], sys.argv[2])
r = solve(get("sat"), m, {"steps": "exists"}, deadline=120)
print(json.dumps([r.status.value, r.details["horizon"], list(r.plan or ()), r.details["clauses"]]))
"""


@requires_shared
def test_exists_plan_is_the_same_under_two_hash_seeds():
    folder = SHARED / "benchmarks" / "external" / "strips" / "gripper"
    outs = []
    for seed in ("0", "18"):
        env = {**os.environ, "PYTHONHASHSEED": seed}
        done = subprocess.run([sys.executable, "-c", SCRIPT, str(folder / "domain.pddl"),
                               str(folder / "task05.pddl")], env=env, capture_output=True, text=True,
                              timeout=300, check=True)
        outs.append(json.loads(done.stdout.strip().splitlines()[-1]))
    assert outs[0] == outs[1]
    assert outs[0][0] == "plan" and outs[0][1] < 35

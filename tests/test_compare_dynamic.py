"""planners compare on the thesis's dynamic navigation (section 4.2): GR(1) never collides, GOAP does.

The 1000-run comparison is slow (a GR(1) synthesis and some hundreds of GOAP replans); the
normal suite makes the same claims on the small crossing of tests/compare_helpers.py
(tests/test_compare.py::test_simulation_json_shape and tests/test_simulation.py).
"""

from __future__ import annotations

import json

import pytest
from click.testing import CliRunner

from comparisons.cli import compare_command
from tests.helpers import EXAMPLES


@pytest.mark.slow
def test_dynamic_navigation_1000_runs():
    args = [str(EXAMPLES / "dynamic_navigation.adl"), "--backends", "gr1,goap", "--runs", "1000",
            "--seed", "0", "--jobs", "2", "--timeout", "600", "--json"]
    result = CliRunner().invoke(compare_command, args, catch_exceptions=False)
    out = json.loads(result.stdout)
    assert out["verdict"] == "not_applicable"
    gr1, goap = out["simulation"]["gr1"], out["simulation"]["goap"]
    assert gr1["runs"] == goap["runs"] == 1000
    assert gr1["collisions"] == 0 and gr1["interrupts"] == 0 and gr1["witness"] is None
    assert gr1["goal_reached"] == 1000
    assert goap["collisions"] > 0 and goap["interrupts"] > 0
    assert goap["witness"]["kind"] == "collision"

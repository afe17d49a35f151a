"""The search for the minimum battery of table 4.5 (comparisons.reproduction)."""

from __future__ import annotations

from comparisons.reproduction import BATTERY_MAX, THESIS_45, switching_row
from tests.helpers import EXAMPLES

CASE1 = EXAMPLES / "switching" / "case1.adl"


def test_the_thesis_threshold_is_probed_first():
    row = switching_row(CASE1, 1, 16, 120, lambda m: None)
    # the thesis: 16 (case 1, no obstacles); realizable at 16, not at 17
    assert row.min_battery == THESIS_45[0][3] == 16
    assert row.probes == ((16, True), (17, False))
    assert isinstance(row.size, int) and row.size > 0 and row.size_note == ""


def test_a_wrong_first_guess_still_finds_the_largest_realizable_threshold():
    log: list[str] = []
    row = switching_row(CASE1, 1, 3, 120, log.append)
    assert row.min_battery == 16
    tried = [b for b, _ in row.probes]
    assert tried[:2] == [3, 4]
    assert all(ok == (b <= 16) for b, ok in row.probes)
    assert len(tried) <= 8 and max(tried) <= BATTERY_MAX
    assert log[0].startswith("case 1: B = 3: realizable")

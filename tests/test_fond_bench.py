"""``planners bench fond DIR`` on a tiny suite of the FOND suite's layout: table, checks, errors."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

from click.testing import CliRunner

from benchmarks import fond_bench
from planners.cli import main

DATA = Path(__file__).resolve().parent / "fond_data"
HEADER = ("domain,instance,known,PRP,PRP_s,PRP_size,PAL,PAL_s,PAL_size,FSAT-GL,FSAT-GL_s,FSAT-GL_size,"
          "ASP1-fsat,ASP1-fsat_s,ASP1-fsat_size\n")


def suite(tmp_path: Path) -> Path:
    root = tmp_path / "suite"
    (root / "mini").mkdir(parents=True)
    shutil.copy(DATA / "mini-domain.pddl", root / "mini" / "domain.pddl")
    solvable = (DATA / "mini-p01.pddl").read_text()
    (root / "mini" / "p01.pddl").write_text(solvable)
    (root / "mini" / "p02.pddl").write_text("(define (problem mini-2) (:domain mini) (:init (dead)) (:goal (g)))\n")
    (root / "mini" / "p03.pddl").write_text(solvable.replace("mini-1", "mini-3"))
    (root / "labels.csv").write_text(HEADER + "mini,01,SC,solved,0.1,2,solved,0.1,2,no,1,-1,timeout,1,-1\n"
                                     "mini,02,not-SC,no,0.1,-1,no,0.1,-1,no,1,-1,no,1,-1\n"
                                     "mini,03,not-SC,no,0.1,-1,no,0.1,-1,no,1,-1,no,1,-1\n")
    return root


def test_the_campaign_table_and_its_errors(tmp_path):
    root = suite(tmp_path)
    out = tmp_path / "out"
    result = CliRunner().invoke(main, ["bench", "fond", str(root), "--timeout", "20", "--jobs", "1",
                                       "--out", str(out), "-q"])
    assert result.exit_code == 0, result.output
    doc = json.loads((out / "fond.json").read_text())
    by = {r["instance"]: r for r in doc["records"]}
    assert by["01"]["status"] == "realizable" and by["01"]["valid"] is True and by["01"]["policy_size"] == 2
    assert by["02"]["status"] == "unrealizable"
    assert doc["errors"] == ["mini 03: a policy, but known is not-SC"]
    mini, total = doc["summary"]
    assert mini == total | {"domain": "mini"}
    assert (mini["instances"], mini["SC"], mini["not_SC"], mini["solved"], mini["unsolvable"], mini["timeout"]) \
        == (3, 1, 2, 2, 1, 0)
    assert (mini["PRP"], mini["Paladinus"], mini["FOND-SAT"], mini["CFOND-ASP"]) == (1, 1, 0, 0)
    table = (out / "fond.md").read_text()
    assert f"`planners bench fond {root} --timeout 20.0 --jobs 1 --out {out} --quiet` (strong-cyclic" in table
    assert "| mini | 3 | 1 / 2 | 2 | 1 | 0 |" in table
    assert "- mini 03: a policy, but known is not-SC" in table
    assert len((out / "fond.jsonl").read_text().splitlines()) == 3


def test_a_missing_problem_is_a_usage_error(tmp_path):
    root = suite(tmp_path)
    (root / "mini" / "p03.pddl").unlink()
    result = CliRunner().invoke(main, ["bench", "fond", str(root), "--out", str(tmp_path / "o")])
    assert result.exit_code == 2
    assert "mini instance 03: no p03.pddl in" in result.output


def test_instances_pair_dNN_domains_and_unpadded_numbers(tmp_path):
    root = tmp_path / "s"
    (root / "f").mkdir(parents=True)
    for name in ("d01.pddl", "p01.pddl", "p7.pddl", "domain.pddl"):
        (root / "f" / name).write_text("")
    (root / "f" / "domain.pddl").unlink()
    (root / "labels.csv").write_text(HEADER + "f,01,SC" + ",x" * 12 + "\n")
    (inst,) = fond_bench.instances(root)
    assert (inst.domain_file.name, inst.problem_file.name, inst.name) == ("d01.pddl", "p01.pddl", "f/p01")
    (root / "labels.csv").write_text(HEADER + "f,7,SC" + ",x" * 12 + "\n")
    (root / "f" / "d7.pddl").write_text("")
    (inst,) = fond_bench.instances(root)
    assert (inst.domain_file.name, inst.problem_file.name) == ("d7.pddl", "p7.pddl")


def test_every_kth_instance_of_each_domain(tmp_path):
    root = suite(tmp_path)
    assert [i.number for i in fond_bench.instances(root)] == ["01", "02", "03"]
    assert [i.number for i in fond_bench.instances(root, every=2)] == ["01", "03"]
    assert [i.number for i in fond_bench.instances(root, ("mini",), every=5)] == ["01"]
    result = CliRunner().invoke(main, ["bench", "fond", str(root), "--every", "0", "-q"])
    assert result.exit_code == 2 and "--every" in result.output

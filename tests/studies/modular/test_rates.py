"""Existence and rates of the modular findings, said apart (`handbuilt_report.existence`,
`reconcile`, `tools/modular_rates.py`), on hand-made summaries."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import pytest

from evorobo_studies.modular.analysis import rate
from evorobo_studies.modular.handbuilt import report as hr

ROOT = Path(__file__).resolve().parents[3]
spec = importlib.util.spec_from_file_location("modular_rates", ROOT / "tools" / "modular_rates.py")
tool = importlib.util.module_from_spec(spec)
spec.loader.exec_module(tool)

KEYS = ("finding", "finding_rest", "finding_motion", "climbs_first_step")


def _rates(**k):
    n = k.pop("n")
    return {key: rate(k.get(key, 0), n) for key in KEYS}


def _summary():
    ev = [{"experiment": "big", "evaluations_per_run": 40000, "rates": _rates(n=6, finding=5,
                                                                               finding_motion=5)},
          {"experiment": "small", "evaluations_per_run": 3600,
           "rates": _rates(n=20, climbs_first_step=10)},
          {"experiment": "mid", "evaluations_per_run": 10000,
           "rates": _rates(n=20, finding=1, finding_rest=1, climbs_first_step=3)}]
    bodies = {"col": {"task": "stairs", "role": "control",
                      "rates": _rates(n=3, climbs_first_step=3)},
              "hook": {"task": "stairs", "role": "finding",
                       "rates": _rates(n=3, finding=2, finding_rest=2, climbs_first_step=3)}}
    return {"bodies": bodies, "arenas": {"stairs": {"evolved": ev,
                                                    "random": {"rates": _rates(n=50)}}}}


def test_found_at_all_is_the_first_budget_with_a_hit_beside_each_budgets_rate():
    rows = {r["reading"]: r for r in hr.existence(_summary(), "stairs")}
    f = rows["finding"]
    assert [b["evaluations"] for b in f["by_budget"]] == [3600, 10000, 40000]
    assert [(b["k"], b["n"]) for b in f["by_budget"]] == [(0, 20), (1, 20), (5, 6)]
    assert f["found_at_all"] and f["first_budget"] == 10000
    assert (f["evolved_all_budgets"]["k"], f["evolved_all_budgets"]["n"]) == (6, 46)
    assert f["by_budget"][0]["ci"] == pytest.approx(rate(0, 20)["ci"])
    assert f["hand_built_bodies_with_it"] == ["hook"]
    assert (f["hand_built_runs"]["k"], f["hand_built_runs"]["n"]) == (2, 6)
    assert rows["finding_motion"]["first_budget"] == 40000
    assert rows["climbs_first_step"]["first_budget"] == 3600
    assert rows["climbs_first_step"]["hand_built_bodies_with_it"] == ["col", "hook"]
    # a reading no run shows: not found at all, whatever the budgets
    s = _summary()
    for e in s["arenas"]["stairs"]["evolved"]:
        e["rates"]["finding_rest"] = rate(0, e["rates"]["finding_rest"]["n"])
    rest = {r["reading"]: r for r in hr.existence(s, "stairs")}["finding_rest"]
    assert not rest["found_at_all"] and rest["first_budget"] is None
    text = hr.existence_markdown(hr.existence(_summary(), "stairs"))
    assert "| stairs | the finding, either reading | yes (10000) | 3600: 0/20 = 0 % [0, 17]" in text
    assert "| stairs | at rest | yes (10000) |" in text


def _best(shape="flat", steps=1.0, finding=True):
    return {"stairs_finding": finding, "rear_support_shape": shape, "steps": steps}


def _desc(rest, motion, shape="flat", steps=1.0, fitness=1.0):
    return {"stairs_finding": rest or motion, "stairs_finding_rest": rest,
            "stairs_finding_motion": motion, "rear_support_shape": shape, "steps": steps,
            "fitness": fitness}


def test_the_two_tables_rates_are_reconciled_run_by_run_with_the_cause():
    main = {"experiment": "modular-stairs", "arena": "stairs", "runs": [
        {"run": 0, "best_fitness": 2.0, "best": _best()},  # the same
        {"run": 1, "best_fitness": 1.0, "best": _best()},  # no longer climbs
        {"run": 2, "best_fitness": 1.0, "best": _best(shape="flat")},  # read straight now
        {"run": 3, "best_fitness": 1.0, "best": _best(shape="none", finding=False)},  # motion
        {"run": 4, "best_fitness": 0.5, "best": _best(shape="none", steps=0.5, finding=False)},
    ]}
    descs = [_desc(True, True), _desc(False, False, steps=0.55),
             _desc(False, False, shape="none"), _desc(False, True, shape="none"),
             _desc(False, False, shape="none", steps=0.5)]
    rec = hr.reconcile(main, descs)
    assert rec["then_reading"] == "rest"
    r = rec["rates"]
    assert [(r[k]["k"], r[k]["n"]) for k in ("then", "rest", "motion", "either")] == [
        (3, 5), (1, 5), (2, 5), (2, 5)]
    assert rec["lost_at_rest"] == [1, 2] and rec["gained_at_rest"] == []
    assert rec["motion_only"] == [3]
    causes = {x["run"]: x["causes"] for x in rec["runs"]}
    assert causes[0] == [] and causes[4] == []
    assert causes[1] == ["simulation: climbing level 1.00 -> 0.55"]
    assert causes[2] == ["rest-pose rule: support flat -> none"]
    assert causes[3] == ["motion reading only"]
    text = hr.reconcile_markdown([rec])
    assert "| modular-stairs | 3/5 = 60 % [15, 95] (rest) | 1/5 = 20 % [1, 72] |" in text
    assert "run 2: rest-pose rule: support flat -> none" in text
    # a summary that already has both readings is compared on either reading
    main["runs"][0]["best"]["stairs_finding_motion"] = True
    assert hr.reconcile(main, descs)["then_reading"] == "either"
    with pytest.raises(ValueError, match="one re-measured"):
        hr.reconcile(main, descs[:2])


def test_the_tool_refuses_bad_input_in_one_line_and_writes_nothing(tmp_path, capsys):
    from evorobo_studies.modular.handbuilt.analysis import STORED

    out = tmp_path / "out"
    assert tool.main(["--main", str(STORED), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "a hand-built summary, not an evolved" in err[0]
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"runs": "no"}))
    assert tool.main(["--main", str(bad), "--out", str(out)]) == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 1
    assert not out.exists()


def test_the_tool_writes_the_existence_table_from_the_stored_summary(tmp_path, capsys):
    out = tmp_path / "out"
    assert tool.main(["--out", str(out)]) == 0
    s = json.loads((out / "rates.json").read_text())
    assert {(e["arena"], e["reading"]) for e in s["existence"]} >= {("plane", "finding"),
                                                                   ("stairs", "finding")}
    assert s["reconcile"] == [] and "Found at all" in (out / "rates.md").read_text()

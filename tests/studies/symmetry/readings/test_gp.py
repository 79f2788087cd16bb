"""The GP under the readings that reorder B: the criteria to move a default, on hand-made rows."""

import json
import math

import pytest

from evorobo_studies.symmetry.readings import gp as rt

CHAPTER = {"fitness": {"A": 0.218, "B": 0.278}}


def sens(inc_hi, fit_a=0.22, fit_b=0.28, runs=20):
    return {"incidence_B": [inc_hi / 2, [0.0, inc_hi]], "fit_A": [fit_a, [fit_a - .02, fit_a]],
            "fit_B": [fit_b, [fit_b - .02, fit_b]], "runs_A": runs, "runs_B": runs}


def claims(fwd_hi):
    return {"type_i_forward": ("x", "undecided",
                               {"value": fwd_hi / 2, "ci": [0.0, fwd_hi], "runs": 20})}


def test_a_reading_meets_the_criteria_only_when_all_four_hold():
    ok = rt.judge("r", sens(0.6), claims(0.55), CHAPTER)
    assert ok["meets"] and ok["worst"] == 0.0
    # each criterion alone fails it
    assert not rt.judge("r", sens(0.5), claims(0.55), CHAPTER)["meets"]
    assert not rt.judge("r", sens(0.6), claims(0.5), CHAPTER)["meets"]
    assert not rt.judge("r", sens(0.6, fit_a=0.30), claims(0.55), CHAPTER)["meets"]
    assert not rt.judge("r", sens(0.6, fit_b=0.12), claims(0.55), CHAPTER)["meets"]
    # B's fitness 0.122 (Type II as tuned in our model) misses the band 0.2085-0.3475 by
    # (0.278 - 0.122) / 0.278 - 0.25 = 31 % of Table 2
    r = rt.judge("r", sens(0.6, fit_b=0.122), claims(0.55), CHAPTER)
    assert r["miss"]["fitness_B"] == pytest.approx(0.156 / 0.278 - 0.25)


def test_no_data_is_the_largest_shortfall_and_not_a_pass():
    r = rt.judge("r", sens(0.6), {}, CHAPTER)
    assert not r["meets"] and r["miss"]["type_i_forward_A"] == 1.0
    assert math.isnan(r["type_i_forward_A"][0])


def test_nearest_is_the_reading_with_the_smallest_worst_shortfall_never_the_baseline():
    s = {"baseline": sens(0.6), "far": sens(0.1), "near": sens(0.4), "none": None}
    c = {"baseline": claims(0.6), "far": claims(0.6), "near": claims(0.6)}
    t = rt.judge_all(s, c, CHAPTER, ["baseline", "far", "near", "none"])
    assert [r["variant"] for r in t["rows"]] == ["baseline", "far", "near"]
    assert t["meets"] == [] and t["nearest"] == "near"
    text = rt.md(t, CHAPTER)
    assert "nearest: near" in text
    assert sum(ln.startswith("| ") for ln in text.splitlines()) == 5  # head, chapter, 3 rows
    s["near"] = sens(0.7)
    t = rt.judge_all(s, c, CHAPTER, ["baseline", "far", "near"])
    assert t["meets"] == ["near"] and "Meeting every criterion: near." in rt.md(t, CHAPTER)


def test_merge_causes_takes_the_rerun_readings_from_the_summary():
    from evorobo_studies.symmetry.analysis import stored as st

    stored = json.loads(json.dumps(st.load()))
    res = stored["result"]
    # a stored reading of fewer runs (hand-made: every stored reading now has 20 a case)
    res["sensitivity"]["heading-axis"] = dict(res["sensitivity"]["heading-axis"], runs_A=10,
                                              runs_B=10)
    base = res["sensitivity"]["baseline"]
    pivot = dict(base, runs_A=20, runs_B=20, incidence_B=[0.3, [0.1, 0.5]])
    claims_base = {r["key"]: r["by_variant"]["baseline"] for r in res["verdicts"]}
    no_data = ("1 noise ratio(s) stored", "no data", {})
    pivot_claims = dict(claims_base, a_falls=no_data,
                        b_symmetry=("B 30 %", "undecided",
                                    {"value": 0.3, "ci": [0.1, 0.6], "runs": 20}),
                        type_i_forward=("50 % forward", "undecided",
                                        {"value": 0.5, "ci": [0.3, 0.6], "runs": 20}))
    result = {"claims": {"baseline": dict(claims_base, a_falls=no_data),
                         "pivot": pivot_claims},
              "sensitivity": {"baseline": base, "pivot": pivot}}
    out = st.merge_causes(stored, result, [], "test")
    assert out["causes"]["rerun_variants"] == ["pivot"]
    assert out["result"]["sensitivity"]["pivot"] == pivot
    assert "| pivot | 20/20 |" in out["result"]["sensitivity_md"]
    test = out["result"]["reading_test"]
    names = [r["variant"] for r in test["rows"]]
    assert names[:2] == ["baseline", "pivot"]
    # the stored readings of fewer runs beside them, with their own runs
    assert "heading-axis" in names and {r["variant"]: r["runs"] for r in test["rows"]}[
        "heading-axis"] == (10, 10)
    # B's incidence from the claim's interval (reaching 57.5 %), A's forward Type I likewise,
    # the baseline's fitness: every criterion met
    assert test["nearest"] == "pivot" and test["meets"] == ["pivot"]
    assert "Meeting every criterion: pivot." in out["result"]["reading_test_md"]
    rows = {r["key"]: r for r in out["result"]["verdicts"]}
    assert "pivot" in rows["b_symmetry"]["by_variant"]
    # a summary at noise 0 alone has no data for the noise trends: the stored claims stay
    assert rows["a_falls"]["by_variant"]["baseline"][1] == "untestable"
    was = {r["key"]: r for r in res["verdicts"]}["a_falls"]["by_variant"].get("pivot")
    got = rows["a_falls"]["by_variant"].get("pivot")
    # what was stored (if anything), never the summary's no-data claim
    assert (got is None and was is None) or list(got[:2]) == list(was[:2])
    # without rerun readings nothing of the kind is added
    again = st.merge_causes(stored, None, [], "t")
    assert again["result"].get("reading_test") == stored["result"].get("reading_test")
    assert again["causes"]["rerun_variants"] == []

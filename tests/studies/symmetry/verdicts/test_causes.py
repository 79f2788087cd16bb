"""Causes judged against the model (causes.py) and the verdict rules (verdicts.py), each rule
on hand-made summaries: (a) rewarded by rank, margin and the chapter's own fitness, never by
our GP's mean; (b) search only on positive evidence; (c) a run is one observation;
(d) untestable with the runs needed; (e) a variant's weight follows its runs and intervals;
(f) Type I by structure and by behaviour apart; (g) each case's motor evidence on its own."""

import pytest

from evorobo_studies.symmetry.presets import CHAPTER
from evorobo_studies.symmetry.search import analysis as ss
from evorobo_studies.symmetry.verdicts import analysis as vd
from evorobo_studies.symmetry.verdicts import causes
from evorobo_studies.symmetry.verdicts.stored import from_stored

# the default model's B: cross4 best (0.107), Type II third (0.127); A: Type I forward far back
B = {"cross4": {"rank": 1, "fitness": 0.107}, "other": {"rank": 2, "fitness": 0.110},
     "II": {"rank": 3, "fitness": 0.127}, "I-backward": {"rank": 30, "fitness": 0.30},
     "I-forward": {"rank": 60, "fitness": 0.36}}
A = {"other": {"rank": 1, "fitness": 0.076}, "I-backward": {"rank": 2, "fitness": 0.149},
     "II": {"rank": 22, "fitness": 0.193}, "I-forward": {"rank": 90, "fitness": 0.29}}
STILL = {"A": 0.39, "B": 0.50}


def ctx(b=B, a=A, motor=None, seeded=None, present=None):
    return {"best": {"A": dict(a), "B": dict(b)}, "motor": motor or {}, "chapter": CHAPTER,
            "still": STILL, "seeded": seeded or {}, "present": present or {}}


def row(key, verdict, runs=20, **by):
    st = vd.stat(0.05, (0.0, 0.15), runs, None)
    have = {"baseline": ("v", verdict, st)}
    have.update(by)
    return {"key": key, "claim": vd.CLAIMS[key], "value": "v", "verdict": verdict,
            "by_variant": have}


def test_a_rewarded_by_rank_margin_and_the_chapters_fitness():
    r = causes.rewarded("II", "B", B, CHAPTER, 0.50)
    assert r["rank"] == 3 and r["rival"] == "cross4"
    assert r["margin"] == pytest.approx(0.127 / 0.107 - 1)  # +19 %: more than 15 % behind
    lo, hi = r["chapter_range"]
    assert lo == pytest.approx((0.278 - 0.425 * 0.50) / 0.575) and hi == 0.278  # II better
    assert not r["rewarded"]
    near = {**B, "II": {"rank": 2, "fitness": 0.118}}  # within 15 % of the rival
    assert causes.rewarded("II", "B", near, CHAPTER, 0.50)["rewarded"]
    # tuned far below what the chapter's Type II can score: over-rewarded
    best = {**B, "II": {"rank": 1, "fitness": 0.05}}
    r = causes.rewarded("II", "B", best, CHAPTER, 0.50)
    assert r["rewarded"] and r["over"]
    assert causes.cause(row("b_symmetry", "not reproduced"), ctx(b=best))[0] == "model"
    # Type I in A: the chapter does not say it beats the rest: the upper end is set by the
    # model's optimum, (T - (1 - s) F_opt) / s
    lo, hi = causes.chapter_range("I-forward", "A", CHAPTER, 0.39, 0.076)
    assert hi == pytest.approx((0.218 - 0.475 * 0.076) / 0.525)


def test_a_the_gp_mean_plays_no_part():
    # the same model, the GP's value and interval anything: the cause of a model gap stays
    for v, ci in ((0.9, (0.8, 1.0)), (0.05, (0.0, 0.1)), (0.3, (0.2, 0.4))):
        st = vd.stat(v, ci, 20, None)
        r = {**row("b_symmetry", "not reproduced"),
             "by_variant": {"baseline": ("v", "not reproduced", st)}}
        assert causes.cause(r, ctx())[0] == "model"


def test_b_search_needs_positive_evidence():
    good = {**B, "II": {"rank": 1, "fitness": 0.115}}  # rewarded, within the chapter's range
    assert causes.cause(row("b_symmetry", "not reproduced"), ctx(b=good))[0] == "open"
    decided = vd.stat(0.6, (0.4, 0.8), 20, None)
    few = vd.stat(0.6, (0.4, 0.8), 5, None)
    c = causes.cause(row("b_symmetry", "not reproduced", mut60=("v", "reproduced", decided)),
                     ctx(b=good))
    assert c[0] == "search" and "mut60" in c[1]
    assert causes.cause(row("b_symmetry", "not reproduced", mut60=("v", "reproduced", few)),
                        ctx(b=good))[0] == "open"  # 5 runs a case weigh too little
    kept = {"B": {"II": {"runs": 2, "kept": 2}}}
    c = causes.cause(row("b_symmetry", "not reproduced"), ctx(b=good, present=kept))
    assert c[0] == "search" and "2/2" in c[1]
    lost = {"B": {"II": {"runs": 3, "kept": 1}}}
    assert causes.cause(row("b_symmetry", "not reproduced"),
                        ctx(b=good, present=lost))[0] == "open"


def test_the_seeded_test_by_the_issues_rule():
    def s(kept, f):
        return {"kind": "II", "runs": 20, "kept_runs": kept, "fitness": f}
    assert causes.seeded_outcome(s(18, 0.12), "B", CHAPTER)["outcome"] == "model"
    assert causes.seeded_outcome(s(18, 0.27), "B", CHAPTER)["outcome"] == "search"
    assert causes.seeded_outcome(s(3, 0.27), "B", CHAPTER)["outcome"] == "model or selection"
    good = {**B, "II": {"rank": 1, "fitness": 0.115}}
    r = row("b_symmetry", "not reproduced")
    assert causes.cause(r, ctx(b=good, seeded={"B": s(18, 0.27)}))[0] == "search"
    assert causes.cause(r, ctx(b=good, seeded={"B": s(3, 0.27)}))[0] == "model or selection"
    assert causes.cause(r, ctx(b=good, seeded={"B": s(18, 0.12)}))[0] == "model"


def _rows(kinds_per_run, fitness, theta=None, forward=True):
    rows = []
    for run, kinds in enumerate(kinds_per_run):
        for k in kinds:
            th = theta if k == "II" else None
            rows.append({"run": run, "kind": "I" if k.startswith("I-") else k,
                         "forward": k == "I-f" or (k == "I" and forward),
                         "symmetric": k == "II", "theta_cpa": th,
                         "fitness": fitness + 0.01 * run, "bias": -30.0 if k.startswith("I")
                         else None, "indices": [30.0 + run, 17.0, 60.0 - run]})
    return rows


def test_c_a_run_is_one_observation():
    a = _rows([["I-f"] * 10] * 10, 0.2)
    # 10 symmetric elites, all from one run of 20: within 10 deg, but one observation
    b = _rows([["II"] * 10] + [["other"] * 10] * 19, 0.28, theta=2.0)
    v = vd.claim_values({"A": a, "B": b}, {})
    assert v["theta_small"][1] == "untestable"
    assert v["theta_small"][2]["runs"] == 1
    assert v["theta_small"][2]["needed"] == 100  # 5 such runs at 1 in 20
    assert v["corr"][1] == "untestable"
    assert v["corr"][2]["needed"] == 20 * vd.runs_for_corr(0.38)
    # shares are the runs' means: a run of 1 elite weighs as much as a run of 10
    rows = _rows([["I-f"]] + [["other"] * 10], 0.2)
    assert vd.run_share(lambda r: r["kind"] == "I")(rows) == 0.5


def test_d_untestable_says_the_runs_it_needs():
    assert vd.runs_for_share(0.10, 0.0) == 19  # a fall from the chapter's 10 % to 0
    flat = {r: _rows([["other"] * 10] * 20, 0.2) for r in (0, 25, 50, 75, 100)}
    v = vd.claim_values({}, {"A": flat, "B": flat})
    assert v["a_falls"][1] == "untestable" and v["a_falls"][2]["needed"] == 19
    assert v["b_peaks"][1] == "untestable"
    assert v["b_peaks"][2]["needed"] == vd.runs_for_share(0.10, 0.0)
    c = causes.cause({**row("a_falls", "untestable"),
                      "by_variant": {"baseline": v["a_falls"]}}, ctx())
    assert c[0] == "untestable" and "19 runs per ratio" in c[2]
    # an estimate on the right side whose interval holds 0 is undecided, with the runs
    assert vd.line_verdict(0.02, (-0.01, 0.05), 20, up=True) == ("undecided", 45)


def test_e_a_variants_weight_follows_its_runs_and_interval():
    dec = vd.stat(0.1, (0.05, 0.15), 20, None)
    dec10 = vd.stat(-0.1, (-0.2, -0.05), 10, None)
    und = vd.stat(0.0, (-0.3, 0.3), 10, 400)
    rows = vd.verdicts({"baseline": {"fitter": ("x", "reproduced", dec)},
                        "n5": {"fitter": ("y", "undecided", und)}})
    assert rows[0]["verdict"].startswith("reproduced") and "undecided" in rows[0]["verdict"]
    rows = vd.verdicts({"baseline": {"fitter": ("x", "reproduced", dec)},
                        "n5": {"fitter": ("y", "not reproduced", dec10)},
                        "n10": {"fitter": ("z", "reproduced", dec10)}})
    v = rows[0]["verdict"]
    assert v.startswith("depends on a reading: reproduced under baseline (20), n10 (10); "
                        "not reproduced under n5 (10)")
    assert rows[0]["weights"] == {"reproduced": 30, "not reproduced": 10}


def test_f_type_i_by_structure_and_by_behaviour():
    back = _rows([["I-b"] * (3 + run % 6) + ["other"] * (7 - run % 6) for run in range(20)],
                 0.2)
    v = vd.claim_values({"A": back}, {})
    assert v["type_i"][1] == "reproduced"  # 60 % by structure
    assert v["type_i_forward"][1] == "not reproduced"  # none drives forward
    fwd = _rows([["I-f"] * (3 + run % 6) + ["other"] * (7 - run % 6) for run in range(20)],
                0.2)
    assert vd.claim_values({"A": fwd}, {})["type_i_forward"][1] == "reproduced"
    # the forward kind has its own rank in the landscape: A's forward Type I is far back
    c = causes.cause(row("type_i_forward", "not reproduced"), ctx())
    assert c[0] == "model" and "forward Type I" in c[1]


def test_g_each_cases_motor_evidence_stands_on_its_own():
    def case(opt, robot):
        e = {"fitness": opt, "ci": [opt, opt], "type": "other"}
        return {"optimum": e, "chapter_robot": {"constrained": {**e, "fitness": robot}}}
    stored = {"readings": {"pivot": {"what": "p", "cases": {"A": case(0.03, 0.30),
                                                            "B": case(0.27, 0.28)}}}}
    (r,) = ss.motor_evidence(stored, CHAPTER)
    assert r["cases"]["B"]["evidence"] and not r["cases"]["A"]["evidence"]
    assert not r["moves_default"]
    # the causes name the readings under which the case's kind is rewarded, that case only
    pivot_b = {**B, "II": {"rank": 1, "fitness": 0.106}}
    c = causes.cause(row("b_symmetry", "not reproduced"),
                     ctx(motor={"pivot": {"A": A, "B": pivot_b}}))
    assert c[0] == "model" and "the GP under pivot" in c[2]
    # once the GP has run under the reading, what it gave is said instead
    ran = row("b_symmetry", "not reproduced",
              pivot=("B 10.0 % [0, 18]", "not reproduced", vd.stat(0.1, (0, .18), 20, None)))
    c = causes.cause(ran, ctx(motor={"pivot": {"A": A, "B": pivot_b}}))
    assert c[2] == "the GP ran under pivot: B 10.0 % [0, 18], not reproduced"
    c = causes.cause(row("type_i_forward", "not reproduced"),
                     ctx(motor={"pivot": {"A": A, "B": pivot_b}}))
    assert "no reading tried" in c[2]


def test_stored_variants_under_the_new_rules():
    sens = {"runs_A": 10, "runs_B": 10, "type_i_A": [0.45, [0.30, 0.60]],
            "incidence_B": [0.17, [0.0, 0.40]], "within10_B": [0.94, [0.71, 1.0], 17]}
    f = from_stored("fitter", ("B - A = +0.082 [+0.027, +0.128] (A 0.197, B 0.278)", "x"), sens)
    assert f[1] == "reproduced" and f[2]["runs"] == 10
    assert from_stored("type_i", ("t", "partly"), sens)[1] == "reproduced"
    assert from_stored("b_symmetry", ("B 17.0 % [0, 40], B - A +7.0 [-30, +40] points", "p"),
                       sens)[1] == "not reproduced"
    th = from_stored("theta_small", ("94 %", "reproduced"), sens)
    assert th[1] == "untestable"  # 17 elites from 2 to 10 runs: the units are not known
    assert from_stored("type_i_forward", ("t", "partly"), sens)[1] == "no data"
    assert from_stored("a_falls", ("1 noise ratio(s) stored", "no data"), sens)[1] == "no data"


def test_the_verdict_table_has_a_column_what_would_change_it():
    rows = causes.add_causes([row("b_symmetry", "not reproduced")], ctx())
    md = causes.verdicts_md(rows, "Verdicts")
    head = [ln for ln in md.splitlines() if ln.startswith("| claim")][0]
    assert head.endswith("| cause | what would change it |")
    assert md.count("\n- ") == 1 + len(causes.CAUSE_RULES)
    assert rows[0]["cause"] == "model" and rows[0]["change"]


@pytest.mark.parametrize("r, verdict", [(0.45, "reproduced"), (0.9, "not reproduced"),
                                        (0.2, "untestable")])
def test_c_the_correlation_is_taken_over_runs(r, verdict):
    import numpy as np

    n = 60
    rng = np.random.default_rng(3)
    x = rng.normal(size=n)
    y = rng.normal(size=n)
    x = (x - x.mean()) / x.std()
    y -= y.mean()
    y -= (y @ x) / (x @ x) * x  # orthogonal to x: corr(x, r x + s y) is exactly r
    y /= y.std()
    theta = 5 + x  # within 10 deg
    fit = 0.2 + 0.02 * (r * x + np.sqrt(1 - r * r) * y)
    rows = [{"run": i, "kind": "II", "symmetric": True, "theta_cpa": float(theta[i]),
             "fitness": float(fit[i]), "indices": [30.0, 17.0, 60.0]} for i in range(n)
            for _ in range(3)]  # 3 near-copies a run: one observation each run
    v = vd.claim_values({"B": rows}, {})["corr"]
    assert v[2]["runs"] == n and v[2]["value"] == pytest.approx(r)
    assert v[1] == verdict


def _unmeasured(stored: dict) -> dict:
    """The stored summary as if no merge had measured a claim from the elites (every claim then
    read back from its stored text)."""
    import copy

    assert stored is not None
    out = copy.deepcopy(stored)
    for row in out["result"]["verdicts"]:
        for v in row["by_variant"].values():
            if len(v) > 2 and isinstance(v[2], dict):
                v[2].pop("measured", None)
    return out


def test_a_claim_measured_by_an_earlier_merge_is_kept_by_the_next():
    from evorobo_studies.symmetry.analysis import stored as st

    stored = st.load()
    rows = {r["key"]: r for r in stored["result"]["verdicts"]}
    fwd = rows["type_i_forward"]["by_variant"]["baseline"]
    measured = rows["type_i_forward"]["by_variant"]["baseline"][:2]
    again = {r["key"]: r for r in st.merge_causes(stored, None, [], "t")["result"]["verdicts"]}
    assert fwd[2].get("measured")  # the stored summary measured it (causes.sh, step 4)
    assert list(again["type_i_forward"]["by_variant"]["baseline"][:2]) == list(measured)
    # and an unmeasured claim of the same kind is read from its text: no data
    plain = {r["key"]: r for r in st.merge_causes(_unmeasured(stored), None, [], "t")[
        "result"]["verdicts"]}
    assert plain["type_i_forward"]["base_verdict"] == "no data"


def test_merge_causes_recomputes_every_stored_verdict_by_the_new_rules():
    from evorobo_studies.symmetry.analysis import stored as st

    stored = _unmeasured(st.load())
    seeded = {"seeded-II": {"B": {"kind": "II", "runs": 20, "kept_runs": 17, "share": 0.6,
                                  "share_ci": [0.45, 0.75], "fitness": 0.121,
                                  "fitness_ci": [0.11, 0.13], "fitness_elites": 0.15,
                                  "fitness_elites_ci": [0.13, 0.17]}}}
    for result in (None, {"seeded": seeded}):
        out = st.merge_causes(stored, result, [], "test")
        rows = out["result"]["verdicts"]
        assert [r["key"] for r in rows] == list(vd.CLAIMS)
        assert all(r["cause"] in causes.CAUSE_RULES and r["change"] for r in rows)
        md = out["result"]["verdicts_md"]
        assert "| cause | what would change it |" in md
        by = {r["key"]: r for r in rows}
        # the stored baseline has no record of its Type I's behaviour: no data, and what
        # would change it is the measurement, not more runs
        assert by["type_i_forward"]["base_verdict"] == "no data"
        assert "analysed again" in by["type_i_forward"]["change"]
        # the noise floor (A's incidence 0 % at noise 0): untestable, with the runs it needs
        assert by["a_falls"]["base_verdict"] == "untestable"
        assert "19 runs per ratio" in by["a_falls"]["change"]
        assert out["causes"]["baseline_rerun_equals_stored"] is None
    assert "seeded-II" in out["result"]["seeded_md"] and "**model**" in \
        out["result"]["seeded_md"]  # kept, tuned to 0.121: more than 25 % better than 0.278
    assert out["result"]["seeded"] == {**(stored["result"].get("seeded") or {}), **seeded}


def test_a_seeded_test_under_another_model_is_not_the_baselines_cause():
    s = {"kind": "II", "runs": 20, "kept_runs": 20, "share": 0.9, "share_ci": [0.8, 1.0],
         "fitness": 0.26, "fitness_ci": [0.24, 0.28], "fitness_elites": 0.26,
         "fitness_elites_ci": [0.24, 0.28]}
    assert causes.context(None, {"seeded-II-walk": {"B": s}}, CHAPTER)["seeded"] == {}
    assert causes.context(None, {"seeded-II": {"B": s}}, CHAPTER)["seeded"] == {"B": s}


@pytest.mark.parametrize("args", [["only-one"], ["a.json", "b.db", "c"], ["nope.json", "x.db"]])
def test_merge_causes_bad_input_is_one_line_exit_2(tmp_path, args):
    import subprocess
    import sys

    from evorobo_studies.symmetry.analysis import stored as st

    before = st.PATH.read_bytes()
    r = subprocess.run([sys.executable, "-m", "evorobo_studies.symmetry.analysis.stored",
                        "--merge-causes", *args], capture_output=True, text=True, cwd=tmp_path)
    assert r.returncode == 2
    assert len([ln for ln in r.stderr.splitlines() if ln.strip()]) == 1, r.stderr
    assert st.PATH.read_bytes() == before and list(tmp_path.iterdir()) == []


def test_an_untestable_claim_about_a_robot_says_what_the_model_alone_says():
    c = causes.cause(row("type_i_forward", "no data"), ctx())
    assert c[0] == "untestable" and "the model alone: forward Type I" in c[1]
    assert c[1].endswith("(not rewarded)")
    assert "the model alone" not in causes.cause(row("a_falls", "untestable"), ctx())[1]


def test_merging_twice_gives_the_same_texts():
    from evorobo_studies.symmetry.analysis import stored as st

    once = st.merge_causes(st.load(), None, [], "t")
    twice = st.merge_causes(once, None, [], "t")
    assert [r["value"] for r in once["result"]["verdicts"]] == \
        [r["value"] for r in twice["result"]["verdicts"]]
    assert all(r["value"].count("(stored:") <= 1 for r in twice["result"]["verdicts"])

"""The symmetry study's readings as variants: names, configs, G-P readings, stored
configs of old databases, the sensitivity and verdict tables, and the study's bad input."""

import dataclasses
import subprocess
import sys

import numpy as np
import pytest

from evorobo.runs.encoding import config_hash
from evorobo.tasks.pursuit import draws, sim
from evorobo.tasks.pursuit.model import MORPH_HIGH, MORPH_LOW
from evorobo.tasks.resolve import resolve_config
from evorobo_studies import symmetry
from evorobo_studies.symmetry.variants import analysis as sv


def names(params, prefix="symmetry"):
    return {(s["case"], s["noise"]): s["name"] for s in symmetry.make_specs(params, prefix)}


def test_baseline_names_and_configs_are_those_before_issue_11():
    base = names(symmetry.FULL)
    assert base[("A", 0)] == "symmetry-A-noise000-p300g300n2c80e3"
    assert base[("B", 50)] == "symmetry-B-noise050-p300g300n2c80e3"
    assert names(sv.variant_params(symmetry.FULL, "baseline")) == base
    # a config the study wrote before its readings were keys resolves to the same hash:
    # stored experiments are resumed, not refused
    for spec in symmetry.make_specs(symmetry.FULL, "symmetry"):
        old = {**spec["config"], "task": {k: v for k, v in spec["config"]["task"].items()
                                          if not k.startswith("gp_noise_") and k not in
                                          ("sensor_axis", "target")}}
        assert config_hash(resolve_config(old)) == config_hash(resolve_config(spec["config"]))


def test_variant_names_share_runs_where_the_readings_agree():
    base = names(symmetry.FULL)
    assert names(sv.variant_params(symmetry.FULL, "table-class")) == base  # analysis only
    n5 = names(sv.variant_params(symmetry.FULL, "n5"))
    assert n5[("A", 0)] == "symmetry-A-noise000-p300g300n5c80e3"
    keep = names(sv.variant_params(symmetry.FULL, "keep80-n5"))
    assert keep[("B", 0)] == "symmetry-B-noise000-p300g300n5c20e3"
    for gp in ("gp-sd1", "gp-scale"):
        v = names(sv.variant_params(symmetry.FULL, gp))
        assert v[("A", 0)] == base[("A", 0)]  # G-P readings change nothing at noise 0
        assert v[("A", 25)] != base[("A", 25)] and v[("A", 25)].startswith(base[("A", 25)])
    assert names(sv.variant_params(symmetry.FULL, "gp-scale"))[("B", 100)] == \
        "symmetry-B-noise100-p300g300n2c80e3-gp-scale1c1"
    old = names(sv.variant_params(symmetry.FULL, "old-model"))
    assert old[("A", 0)] == "symmetry-A-noise000-p300g300n2c80e3-axis-heading-target-walk"
    cfg = {s["name"]: s["config"] for s in symmetry.make_specs(
        sv.variant_params(symmetry.FULL, "old-model"), "symmetry")}[old[("A", 0)]]
    task = resolve_config(cfg)["task"]
    assert (task["sensor_axis"], task["target"]) == ("heading", "heading-walk")
    with pytest.raises(Exception, match="unknown variant"):
        sv.parse_variants("baseline,nope")
    assert sv.parse_variants("all") == list(sv.VARIANTS)


def test_gp_noise_readings():
    rng = np.random.default_rng(3)
    geno = rng.uniform(MORPH_LOW + 2, MORPH_HIGH - 2, (4000, 6))
    keys = np.arange(len(geno), dtype=np.int64)
    # the default reading is the kernel call of before: bit for bit
    old = draws.gp_noise(geno, keys, np.uint64(17), 0.5, 1.0 / 3.0, 1.0, MORPH_LOW, MORPH_HIGH)
    assert np.array_equal(sim.develop(geno, 17, 0.5), old)
    # sd 1 deg clipped to +-1: the share disturbed is the ratio, changes reach the clip
    d = sim.develop(geno, 17, 0.5, sd=1.0) - geno
    moved = np.abs(d).max(axis=1) > 0
    assert abs(moved.mean() - 0.5) < 0.03
    assert np.abs(d).max() <= 1.0 + 1e-12 and (np.abs(d) == 1.0).mean() > 0.1
    # scale: every development is disturbed, with sd ratio * 1 deg
    half = sim.develop(geno, 17, 0.5, sd=1.0, mode="scale") - geno
    full = sim.develop(geno, 17, 1.0, sd=1.0, mode="scale") - geno
    assert (np.abs(half).max(axis=1) > 0).all()
    assert 0.4 < half.std() < 0.55 and half.std() < full.std() <= 1.0
    with pytest.raises(ValueError):
        sim.develop(geno, 17, 0.5, mode="twice")


def test_analysis_reads_old_configs_as_the_old_model():
    stored = {"task": {"kind": "pursuit", "case": "B", "trials": 2, "dt": 0.02,
                       "gp_noise": 0.0}}  # a config written before the sensor-axis and target keys
    arena = symmetry.stored_task(stored).arena()
    assert (arena.sensor_axis, arena.target, arena.integrator) == ("heading", "heading-walk",
                                                                   "rk4")
    assert arena.dt == 0.02
    new = resolve_config(symmetry.raw_config(symmetry.FULL, "x", "A", 0, 1))
    arena = symmetry.stored_task(new).arena()
    assert (arena.sensor_axis, arena.target, arena.integrator) == ("radial", "two-wheeled",
                                                                   "exact")


def _rows(run_kinds, fitness, theta=None, bias=None, jitter=0.0):
    """Hand-made elite rows: run_kinds is a list (one per run) of kinds."""
    rows = []
    rng = np.random.default_rng(1)
    for run, kinds in enumerate(run_kinds):
        for k in kinds:
            th = None if k != "II" else (theta if theta is not None else
                                         12.0 if run == 9 else 2.0 + 0.8 * run)
            rows.append({"run": run, "kind": k, "symmetric": k == "II", "theta_cpa": th,
                         "fitness": fitness + 0.01 * run + (0.002 * th if th else 0)
                         + jitter * rng.normal(),
                         "fitness_selected": fitness - 0.05, "bias": bias if k == "I" else None,
                         "indices": [30.0 + run, 17.0, 60.0 - run]})
    return rows


def test_verdicts_follow_their_rules():
    # A: Type I by structure in 3-7 of each run's 10 elites (no behaviour recorded)
    a = _rows([["I"] * (3 + run % 5) + ["other"] * (7 - run % 5) for run in range(10)], 0.20,
              bias=30.0)
    b = _rows([["II"] * (5 + run % 3) + ["other"] * (5 - run % 3) for run in range(10)], 0.28,
              jitter=0.08)
    good = sv.claim_values({"A": a, "B": b}, {})
    assert good["fitter"][1] == "reproduced"
    assert good["type_i"][1] == "reproduced"
    assert good["type_i_forward"][1] == "no data"  # the rows carry no behaviour
    assert good["b_symmetry"][1] == "reproduced"
    assert good["theta_small"][1] == "reproduced"  # 9 of 10 runs within 10 deg
    assert good["theta_small"][2]["runs"] == 10
    assert good["corr"][1] in ("reproduced", "not reproduced", "untestable")
    assert good["structure"][1] == "reproduced"
    bad = sv.claim_values({"A": b, "B": a}, {})  # the cases swapped
    assert bad["fitter"][1] == "not reproduced"
    assert bad["b_symmetry"][1] == "not reproduced"
    assert bad["theta_small"][1] == "untestable"  # no run with symmetric elites
    # noise: A falls, B peaks at 25 % (runs vary within each cell)
    inc = {0: 6, 25: 4, 50: 2, 75: 1, 100: 0}

    def cell(k, other, fit):
        return _rows([["II"] * max(0, k + d) + [other] * (10 - max(0, k + d))
                      for d in (-1, 0, 1, 0, -1, 1)], fit)
    na = {r: cell(k, "I", 0.2) for r, k in inc.items()}
    peak = {0: 2, 25: 8, 50: 5, 75: 3, 100: 2}
    nb = {r: cell(k, "other", 0.3) for r, k in peak.items()}
    v = sv.claim_values({"A": a, "B": b}, {"A": na, "B": nb})
    assert v["a_falls"][1] == "reproduced" and v["b_peaks"][1] == "reproduced"
    v2 = sv.claim_values({"A": a, "B": b}, {"A": {r: na[100 - r] for r in na},
                                            "B": {r: na[r] for r in na}})
    assert v2["a_falls"][1] == "not reproduced" and v2["b_peaks"][1] == "not reproduced"
    flat = {r: _rows([["I"] * 10] * 5, 0.2) for r in inc}  # no symmetric elite anywhere
    v3 = sv.claim_values({"A": a, "B": b}, {"A": flat, "B": flat})
    assert v3["a_falls"][1] == "untestable" and v3["b_peaks"][1] == "untestable"
    rows = sv.verdicts({"baseline": v2, "gp-scale": v})
    by = {r["key"]: r for r in rows}
    assert by["a_falls"]["verdict"].startswith("depends on a reading")
    assert "reproduced under gp-scale (6)" in by["a_falls"]["verdict"]
    assert by["fitter"]["verdict"] == "reproduced"
    md = sv.verdicts_md(rows, "Verdicts")
    assert md.count("\n| ") == len(sv.CLAIMS) + 1 and md.count("\n- ") == len(sv.CLAIMS)
    # the sensitivity table: chapter row first, a row per variant with data
    m = sv.measure(a, b)
    table = sv.sensitivity_md({"baseline": m, "n5": None}, symmetry.CHAPTER, "S")
    lines = [x for x in table.splitlines() if x.startswith("| ")]
    assert lines[1].startswith("| chapter") and lines[2].startswith("| baseline")
    assert len(lines) == 3 and "57.5 %" in lines[1]


TINY = dataclasses.replace(symmetry.QUICK, runs=2, population=24, generations=4, top_k=4,
                           reeval_trials=2, noise=(0,), cases=("A", "B"), classify_trials=2)


def test_tiny_pipeline_runs_a_variant_and_yields_classified_elites(tmp_path):
    db = tmp_path / "s.db"
    base = symmetry.make_specs(TINY, "tiny")
    old = symmetry.make_specs(sv.variant_params(TINY, "walk-target"), "tiny")
    symmetry.run_specs(base + old, db, workers=1, quiet=True)
    res = symmetry.analyse(db, base, TINY, tmp_path / "out", compare=("tiny", None))
    kinds = [k for c in res["cases"].values() for k in ("type_i", "type_ii")
             if c[k] > 0]
    assert kinds, "no elite classified as Type I or Type II"
    assert set(res["sensitivity"]) == {"baseline", "table-class", "walk-target"}
    assert len(res["verdicts"]) == len(sv.CLAIMS)
    allowed = ("reproduced", "partly", "not reproduced", "undecided", "untestable", "no data",
               "depends on a reading")
    assert all(r["verdict"].startswith(allowed) for r in res["verdicts"])
    assert "Sensitivity" in res["tables_md"] and "Verdicts" in res["tables_md"]


@pytest.mark.parametrize("args", [["--variant", "nope"], ["--variant", ","],
                                  ["--variant", "n5,bogus"]])
def test_study_variant_bad_input_is_one_line(tmp_path, args):
    r = subprocess.run([sys.executable, "-m", "evorobo", "study", "symmetry", "--quick",
                        "--db", str(tmp_path / "x.db"), "--quiet"] + args,
                       capture_output=True, text=True)
    assert r.returncode == 2, r.stderr
    assert len(r.stderr.strip().splitlines()) == 1 and "variant" in r.stderr
    assert not (tmp_path / "x.db").exists()


def run_tiny_study(tmp_path, variant: str):
    """`evorobo study symmetry --quick` on Case B, 2 runs of 8 for 1 generation."""
    r = subprocess.run([sys.executable, "-m", "evorobo", "study", "symmetry", "--quick", "--db",
                        str(tmp_path / "v.db"), "--cases", "B", "--noise", "0", "--runs", "2",
                        "--population", "8", "--generations", "1", "--variant", variant,
                        "--out", str(tmp_path / "out"), "--quiet"],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    return r


def sensitivity_rows(stdout: str) -> list[str]:
    return [x.split(" | ")[0] for x in stdout.splitlines() if x.startswith("| ") and "/2 |" in x]


def test_study_command_runs_variants_into_one_database(tmp_path):
    db = tmp_path / "v.db"
    r = run_tiny_study(tmp_path, "baseline,n5,walk-target")
    from evorobo.runs.store import Store

    with Store(db, readonly=True) as store:
        names = set(store.experiments()["name"])
    stem = "symmetry-quick-B-noise000-p8g1"
    assert names == {f"{stem}n2c80e3", f"{stem}n5c80e3", f"{stem}n2c80e3-target-walk"}
    assert sensitivity_rows(r.stdout) == ["| baseline", "| table-class", "| n5", "| walk-target"]
    assert any(x.startswith("Verdicts") for x in r.stdout.splitlines())
    # a quick run shows the full study's stored verdicts beside its own, labelled as such
    assert "For comparison, not this run: the full study, stored summary of" in r.stdout
    # with the verdicts by the rules judged against the model and the stored census beside them
    assert "| cause | what would change it |" in r.stdout
    assert "For comparison, not this run: the structure census at the chapter's fitness " \
           "(stored)" in r.stdout


def test_a_variant_run_alone_is_labelled_as_itself(tmp_path):
    """`--variant n5` on its own: its runs are the n5 row, not a "baseline" row (the baseline's
    runs are not in the database, so no baseline row)."""
    assert sensitivity_rows(run_tiny_study(tmp_path, "n5").stdout) == ["| n5"]


def test_the_stored_full_study_summary_is_complete():
    from evorobo_studies.symmetry.analysis import stored as symmetry_stored

    stored = symmetry_stored.load()
    assert stored is not None, "src/evorobo_studies/symmetry/data/symmetry_full.json is missing"
    res = stored["result"]
    p = res["params"]
    assert (p["runs"], p["population"], p["generations"]) == (20, 300, 300)
    assert sorted(res["noise"]["A"]) == [0, 25, 50, 75, 100] == sorted(res["noise"]["B"])
    assert len(res["verdicts"]) == len(sv.CLAIMS) and "baseline" in res["sensitivity"]
    # every verdict and cause by the rules judged against the model, with what would change it
    from evorobo_studies.symmetry.verdicts.causes import CAUSE_RULES

    assert all(r["cause"] in CAUSE_RULES and r["change"] for r in res["verdicts"])
    assert "| cause | what would change it |" in res["verdicts_md"]
    assert stored["date"] and stored["run_by_commits"]
    assert set(res["cases"]) == {"A", "B"} and res["cases"]["B"]["elites"] == 200


def test_the_report_shows_the_stored_full_study_beside_a_quick_run(tmp_path):
    from evorobo_studies.symmetry import page as symmetry_section
    from evorobo_studies.symmetry.analysis import stored as symmetry_stored
    from evorobo_studies.symmetry.search import analysis as symmetry_search

    sec = symmetry_section.stored_block(tmp_path)
    label = symmetry_stored.label(symmetry_stored.load())
    titles = [t["title"] for t in sec["tables"]]
    # every table is labelled stored: the full study's, or the landscape's
    assert titles and all(label in t or "landscape, stored summary of" in t for t in titles)
    assert any(t.startswith("Verdicts") for t in titles)
    assert any(t.startswith("Sensitivity") for t in titles)
    files = {f["file"] for f in sec["figures"] if f["file"]}
    assert {"symmetry-full-stored-fig9_theta_cpa.png",
            "symmetry-full-stored-table8_noise.png"} <= files
    for f in files:  # drawn, and not blank
        assert (tmp_path / f).stat().st_size > 10_000
    assert all(label in f["caption"] or "landscape, stored summary of" in f["caption"]
               for f in sec["figures"])
    if symmetry_search.load():  # the landscape's table and figure
        assert any(t.startswith("Landscape of the pursuit task") for t in titles)
        if symmetry_search.load()["readings"]["default"].get("census"):
            assert any(t.startswith("Structure census at the chapter's fitness") for t in titles)
            assert any(t.startswith("Basin widths of the class optima") for t in titles)
        assert "symmetry-landscape-stored-landscape.png" in files
    assert "not from this database" in sec["findings"][0]

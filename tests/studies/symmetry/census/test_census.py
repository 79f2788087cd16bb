"""The structure census at the chapter's fitness (census.py, `evorobo pursuit census`): a
hand-made landscape of known composition, hand-made GP runs, the screen's bookkeeping, the
basin widths, the command's files and its bad input."""

import json
import subprocess
import sys

import numpy as np
import pytest

from evorobo.tasks.pursuit.model import Arena
from evorobo_studies.symmetry.census import analysis as cs
from evorobo_studies.symmetry.census import summary as summ

# hand-made structures: the labeller reads them off the table's first entry (0..4)
BY_FIRST = {0: "I-forward", 1: "I-backward", 2: "II", 3: "cross4", 4: "other"}


def label(table, morph):
    return BY_FIRST[int(table[0])]


def fit_by_table(values):
    """A fitness that is each table's own value (first two entries: structure, level)."""
    def fit(tables, morphs, seed, trials):
        return np.array([values[(int(t[0]), int(t[1]))] for t in np.asarray(tables)])
    return fit


def entry(first, second, f, rank):
    from evorobo_studies.symmetry.landscape.tables import table_json

    return {"rank": rank, "fitness": f, "ci": [f - 0.01, f + 0.01], "type": "other",
            "table": table_json([first, second, 0, 0]), "morph": [45, 25, 0, 45, 25, 0]}


# a landscape of 12 classes in case B (band 0.23-0.33): in the band 3 Type II, 2 Type I
# forward, 1 cross4; better than the band 1 cross4 and 1 other; worse 4 (never counted)
LAND = [(3, 0, 0.10), (4, 0, 0.20), (2, 0, 0.24), (2, 1, 0.25), (2, 2, 0.30), (0, 0, 0.26),
        (0, 1, 0.33), (3, 1, 0.31), (1, 0, 0.34), (1, 1, 0.40), (4, 1, 0.50), (0, 2, 0.60)]


def landscape():
    tables = [entry(a, b, f, k) for k, (a, b, f) in enumerate(LAND)]
    return {"case": "B", "model": cs.model_of(Arena("B", dt=0.02)), "tables": tables,
            "budget": {"validate_trials": 200},
            "chapter_robot": {"free": {**tables[2]}, "constrained": {**tables[2]}}}


def test_the_census_counts_a_hand_made_landscape_of_known_composition():
    values = {(a, b): f for a, b, f in LAND}
    values[(4, 4)] = 0.5  # the robot that never moves
    budget = cs.CensusBudget(robots=50, control=10, perturbations=4, trials=3)
    out = cs.optima_source(landscape(), Arena("B", dt=0.02), (0.23, 0.33), label)
    assert out["classes"] == 12 and out["in_band"] == 6
    sh = out["shares"]
    assert (sh["II"]["k"], sh["I-forward"]["k"], sh["cross4"]["k"], sh["other"]["k"],
            sh["I-backward"]["k"]) == (3, 2, 1, 0, 0)
    assert all(s["n"] == 6 for s in sh.values())
    from evorobo.stats.rates import clopper_pearson

    assert sh["II"]["share"] == 0.5 and sh["II"]["ci"] == pytest.approx(
        list(clopper_pearson(3, 6)))
    assert out["better_than_band"] == {"n": 2, "counts": {"cross4": 1, "other": 1}}
    best = out["class_best"]
    assert best["cross4"]["rank"] == 1 and best["II"]["rank"] == 3
    assert best["I-forward"]["rank"] == 5 and best["I-backward"]["rank"] == 9
    # the basins of the class optima at least as good as 0.33 and of the chapter's robots
    items = cs.basin_items(landscape(), (0.23, 0.33))
    assert [i["name"] for i in items][-2:] == ["chapter's tree, free",
                                               "chapter's tree, constrained"]
    assert len(items) == 8 + 2
    b = cs.basins(items, Arena("B", dt=0.02), budget, label, fit=fit_by_table(values))
    assert all(e["width"] == 1.0 and e["same_structure"] == 4 for e in b)  # flat: every one kept


def test_the_gp_source_counts_runs_not_generations():
    from evorobo.tasks.pursuit.genome import parse_tree, table_of

    trees = {"fwd": "(if L MOVE_F TURN_L)", "ii": "(if L TURN_R MOVE_B)"}
    first = {k: int(table_of(parse_tree(t))[0]) for k, t in trees.items()}
    assert BY_FIRST[first["fwd"]] != BY_FIRST[first["ii"]]

    def g(k, m=0.0):
        return {"tree": trees[k], "morph": [45, 25, m, 45, 25, 0]}
    # run 0: 50 generations of "fwd" in the band; run 1: 3 of "ii" in the band, then "fwd"
    # out of it (m = 1 marks a worse robot); run 2: never in the band
    best = {0: [(i, g("fwd")) for i in range(50)],
            1: [(i, g("ii")) for i in range(3)] + [(i, g("fwd", 1.0)) for i in range(3, 10)],
            2: [(i, g("fwd", 2.0)) for i in range(10)]}

    def fit(tables, morphs, seed, trials):
        return np.array([0.25 if m[2] == 0 else 0.40 for m in np.asarray(morphs)])
    out = cs.gp_source(best, Arena("B", dt=0.02), (0.23, 0.33), cs.CensusBudget(), label,
                       fit=fit)
    assert out["runs"] == 3 and out["runs_in_band"] == 2
    s_f, s_i = BY_FIRST[first["fwd"]], BY_FIRST[first["ii"]]
    assert out["shares"][s_f]["k"] == 1 and out["shares"][s_i]["k"] == 1
    assert out["shares"][s_f]["n"] == 2  # the units are the runs, not the 53 generations
    assert out["generations_in_band"] == 53
    assert out["present"][s_i] == {"runs": 1, "kept": 0}  # present in run 1, lost by the end
    assert out["present"][s_f] == {"runs": 3, "kept": 3}


def test_the_random_source_keeps_its_books():
    values = {(a, b): 0.2 + 0.05 * b + 0.01 * a for a in range(5) for b in range(5)}
    budget = cs.CensusBudget(robots=400, control=50)
    out = cs.random_source(Arena("B", dt=0.02), (0.23, 0.33), budget, label,
                           fit=fit_by_table(values))
    assert out["robots"] == 400 and out["candidates"] == 20  # 25 % then 20 % of those: 5 %
    assert out["in_band"] == sum(s["k"] for s in out["shares"].values())
    assert out["control"]["sampled"] == 50 and out["control"]["rejected"] == 380
    # the screen keeps the best: nothing in the candidates is worse than a reject
    assert out["fitness"] is None or out["fitness"][2] <= 0.33


def test_band_parsing_and_budget():
    assert cs.parse_band(None, "B") == (0.23, 0.33) and cs.parse_band(None, "A") == (0.17, 0.27)
    assert cs.parse_band("0.1, 0.2", "A") == (0.1, 0.2)
    from evorobo.errors import UserError

    for bad, msg in (("0.3,0.2", "inverted"), ("0.2,0.2", "empty"), ("0.2", "LO,HI"),
                     ("a,b", "LO,HI"), ("-0.1,0.2", "below 0")):
        with pytest.raises(UserError, match=msg):
            cs.parse_band(bad, "B")
    with pytest.raises(UserError, match="at least 1 robot"):
        cs.CensusBudget(robots=0).check()


def test_the_labeller_reads_type_i_by_behaviour():
    from evorobo.tasks.pursuit.genome import parse_tree, table_of

    lab = cs.Labeller(Arena("A"), 5)
    fwd = table_of(parse_tree("(if (not L) TURN_L MOVE_F)"))
    back = table_of(parse_tree("(if L MOVE_B TURN_L)"))
    assert lab(fwd, [30, 20, -60, 45, 10, 0]) == "I-forward"
    assert lab(back, [83, 6, -1, 14, 27, 88]) == "I-backward"
    assert len(lab.cache) == 2 and lab(back, [83, 6, -1, 14, 27, 88]) == "I-backward"


def test_the_tables_and_figure(tmp_path):
    values = {(a, b): f for a, b, f in LAND}
    values[(4, 4)] = 0.5
    res = cs.census(Arena("B", dt=0.02), (0.23, 0.33),
                    cs.CensusBudget(robots=40, control=5, perturbations=3, trials=2),
                    landscape(), None, label=label,
                    fit=lambda t, m, s, n: np.array([values.get((int(x[0]), int(x[1])), 0.9)
                                                     for x in t]))
    assert res["still"] == 0.5 and "gp" not in res["sources"]
    md = summ.census_md({"B": res})
    assert "landscape class optima (classes) | 6 of 12 classes" in md
    assert "3/6 = 50.0 %" in md and "GP runs, best of every generation | not given" in md
    assert "chapter's tree, constrained" in summ.basins_md({"B": res})
    f = summ.figure({"B": res}, tmp_path / "c.png")
    assert (tmp_path / "c.png").stat().st_size > 10_000 and f.endswith("c.png")


def _cli(*args, cwd):
    return subprocess.run([sys.executable, "-m", "evorobo", "pursuit", "census", *args],
                          capture_output=True, text=True, cwd=cwd)


@pytest.mark.parametrize("args, msg", [
    (["--band", "0.3,0.2"], "inverted"),
    (["--band", "0.2,0.2"], "empty"),
    (["--budget", "0"], "--budget"),
    (["--budget", "-5"], "--budget"),
    (["--turn", "twirl"], "--turn"),
    (["--case", "C"], "--case"),
    (["--backward-speed", "2"], "--backward-speed"),
    (["--sensor-detect", "blob"], "--sensor-detect"),
    (["--band", "0.3"], "LO,HI"),
    (["--trials", "0"], "--trials"),
])
def test_census_bad_input_is_one_line_exit_2_nothing_written(tmp_path, args, msg):
    out = tmp_path / "out"
    r = _cli("--case", "B", *args, "--out", str(out), cwd=tmp_path)
    assert r.returncode == 2, r.stderr
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and msg in lines[0], r.stderr
    assert not out.exists() and list(tmp_path.iterdir()) == []


def test_census_command_on_a_hand_made_landscape(tmp_path):
    land = tmp_path / "land_B.json"
    land.write_text(json.dumps(landscape()))
    out = tmp_path / "out"
    r = _cli("--case", "B", "--budget", "200", "--trials", "2", "--perturbations", "2",
             "--landscape", str(land), "--out", str(out), cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert "census case B" in r.stderr  # progress on stderr
    res = json.loads((out / "census_B.json").read_text())
    assert res["sources"]["optima"]["classes"] == 12 and res["landscape"] == str(land)
    assert res["sources"]["random"]["robots"] == 200
    assert sorted(p.name for p in out.iterdir()) == ["census.md", "census.png", "census_B.json"]
    # a landscape of another model is refused
    other = json.loads(land.read_text())
    other["model"]["turn"] = "pivot"
    land.write_text(json.dumps(other))
    r = _cli("--case", "B", "--budget", "10", "--landscape", str(land), cwd=tmp_path)
    assert r.returncode == 2 and "another model" in r.stderr


def test_the_model_check_sees_the_readings_of_issue_30():
    from evorobo_studies.symmetry.search.analysis import reading_of

    base = Arena("B", dt=0.02)
    for kw, name in (({}, "default"), ({"turn": "pivot"}, "pivot"),
                     ({"sensor_sd_deg": 3.0}, "sd3"), ({"target_drive": 1.0}, "target-drive"),
                     ({"sensor_detect": "disc"}, "disc")):
        a = Arena("B", dt=0.02, **kw)
        assert reading_of(cs.model_of(a)) == name
        assert cs.same_model(cs.model_of(a), a)
        # a landscape of the default model is not one of the reading's, nor the other way
        assert cs.same_model(cs.model_of(base), a) == (not kw)
        assert cs.same_model(cs.model_of(a), base) == (not kw)

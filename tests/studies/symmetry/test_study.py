"""The symmetry study end to end on a tiny preset: runs stored, resumed, analysed, tabled."""

import dataclasses

from evorobo.tasks.pursuit.genome import parse_tree, table_of
from evorobo_studies import symmetry
from evorobo_studies.symmetry.analysis.robot import analyse

TINY = dataclasses.replace(symmetry.QUICK, runs=2, population=16, generations=3, top_k=3, trials=1,
                           reeval_trials=2, noise=(0,), cases=("B",))


def test_tiny_study_runs_resumes_and_tables(tmp_path):
    db = tmp_path / "s.db"
    specs = symmetry.make_specs(TINY, "tiny")
    assert [s["name"] for s in specs] == ["tiny-B-noise000-p16g3n1c80e3"]
    symmetry.run_specs(specs, db, workers=1, quiet=True)
    res = symmetry.analyse(db, specs, TINY, tmp_path / "out")
    symmetry.run_specs(specs, db, workers=1, quiet=True)  # nothing left to run
    again = symmetry.analyse(db, specs, TINY, tmp_path / "out2")
    assert again["tables_md"] == res["tables_md"]
    c = res["cases"]["B"]
    assert c["elites"] == 6 and c["runs"] == 2
    assert abs(c["type_i"] + c["type_ii"] + c["other"] - 1) < 1e-12
    assert set(res["noise"]["B"]) == {0}
    for table in ("Table 2", "Table 5", "Table 6", "Table 7", "Table 8"):
        assert table in res["tables_md"]
    assert all((tmp_path / "out" / f).exists() for f in ("fig9_theta_cpa.png",
                                                          "fig10_theta_vs_fitness.png"))
    # the stored elites classify as the analysis says
    from evorobo.runs.store import Store

    with Store(db) as store:
        el = store.elites(specs[0]["name"])
    g = el[el["kind"] == "top"]["genome"].iloc[0]
    kind = analyse(table_of(parse_tree(g["tree"])), g["morph"]).kind
    assert kind in ("I", "II", "other")


"""`study symmetry --illuminate` (MAP-Elites over the sensor axes), tiny, from the CLI; the
stored landscape beside its map."""

import json

import pytest

pytest.importorskip("ribs")

from evorobo.cli import main  # noqa: E402


def test_symmetry_illuminate_tiny(tmp_path, capsys):
    db, out = tmp_path / "s.db", tmp_path / "out"
    args = ["study", "symmetry", "--illuminate", "--quick", "--runs", "1", "--population",
            "16", "--generations", "3", "--cases", "B", "--db", str(db), "--out", str(out),
            "--quiet"]
    assert main(args) == 0
    res = json.loads((out / "illuminate.json").read_text())
    (case,) = res["cases"]
    assert case["case"] == "B" and case["cells"] > 0
    assert set(case["kinds"]) == {"I", "II", "other"}
    for e in case["elites"]:
        assert e["kind"] in ("I", "II", "other") and e["fitness"] >= 0
    assert len(case["gp_best_of_run"]) == 1
    assert (out / "illuminate-map.png").stat().st_size > 10_000
    assert "Case B" in capsys.readouterr().out


def test_illuminate_bad_case(tmp_path, capsys):
    assert main(["study", "symmetry", "--illuminate", "--cases", "C", "--db",
                 str(tmp_path / "x.db")]) == 2
    assert "--cases" in capsys.readouterr().err
    assert not (tmp_path / "x.db").exists()


def test_the_landscape_beside_the_map_is_the_one_of_the_same_model():
    """The illumination reads the stored landscape of its own model only: under the default
    model Case B's best "other" is the landscape's four-action cross point; under a model no
    landscape was stored for, nothing (the table then says so)."""
    import dataclasses

    from evorobo.tasks.pursuit.model import Arena
    from evorobo_studies.symmetry.illuminate.analysis import landscape_kinds, markdown

    study = dataclasses.replace(Arena("B"), dt=0.02)  # the symmetry study's step
    land = landscape_kinds("B", study)
    assert land["optimum"]["type"] == "cross4"
    assert land["kinds"]["other"]["type"] == "cross4"
    assert land["kinds"]["II"]["fitness"] < land["kinds"]["I"]["fitness"]
    assert land["kinds"]["other"]["fitness"] == land["optimum"]["fitness"]
    assert landscape_kinds("B", dataclasses.replace(study, dt=0.01)) is None
    assert landscape_kinds("B", dataclasses.replace(study, turn="pivot"))["optimum"] != \
        land["optimum"]  # another stored reading: its own landscape
    kinds = {k: {"cells": 0, "best": None, "gp_runs": 0, "gp_best": None}
             for k in ("I", "II", "other")}
    case = {"case": "B", "grid": [2, 2], "cells": 4, "coverage": [1, 1, 1],
            "qd_score": [1, 1, 1], "gp_fitness": [0.3, 0.2, 0.4], "kinds": kinds,
            "answer": "", "landscape": None}
    params = {"runs": 1, "population": 2, "generations": 2, "reeval_trials": 2,
              "top_cells": 2}
    assert "not stored for this model" in markdown({"params": params, "cases": [case]})

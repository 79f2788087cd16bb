"""`evorobo study modular --rescore` on a stored database: every finished run's best robot in
every cell of the grid, its nominal cell what the run stored, resumed from its files, bad grids
refused with nothing written."""

import json

import numpy as np
import pytest

from evorobo.cli import main
from evorobo.runs.batch import run_experiment
from evorobo.tasks import resolve

GRID = ["--set", "task.robust_steps=[0.002, 0.004]", "--set", "task.robust_frictions=[0.8, 1.0]",
        "--set", "task.robust_poses=2"]


@pytest.fixture(scope="module")
def stored_db(tmp_path_factory):
    d = tmp_path_factory.mktemp("rescore")
    raw = {"experiment": {"name": "modular-stairs-tiny", "seed": 5, "runs": 2},
           "task": {"kind": "modular", "arena": "stairs", "duration": 0.6, "settle": 0.2,
                    "max_modules": 5},
           "genome": {"kind": "gp"},
           "evolution": {"population": 6, "generations": 2, "tournament_size": 2}}
    run_experiment(resolve.resolve_config(raw), d / "runs.db", quiet=True)
    return d / "runs.db"


def test_rescore_a_stored_database(stored_db, tmp_path, monkeypatch, capsys):
    from evorobo.runs.store import Store
    from evorobo_studies.modular.rescore import analysis as rescore

    out = tmp_path / "out"
    assert main(["study", "modular", "--rescore", "--task", "stairs", "--db", str(stored_db),
                 "--out", str(out), *GRID]) == 0
    summary = json.loads((out / "rescore.json").read_text())
    with Store(stored_db, readonly=True) as s:
        runs = s.runs("modular-stairs-tiny").sort_values("index")
    robots = summary["robots"]
    assert [r["label"] for r in robots] == ["run 0", "run 1"]
    assert summary["cells"] == [
        "2 ms, friction 0.8, pose 0", "2 ms, friction 0.8, pose 1", "2 ms, friction 1, pose 0",
        "2 ms, friction 1, pose 1", "4 ms, friction 0.8, pose 0", "4 ms, friction 0.8, pose 1",
        "4 ms, friction 1, pose 0", "4 ms, friction 1, pose 1"]
    for r, (_, row) in zip(robots, runs.iterrows()):
        # the nominal cell is the run's own episode: the stored best fitness, bit for bit
        assert r["nominal_fitness"] == row["best_fitness"] == r["stored_fitness"]
        assert r["cell_fitness"][2] == r["nominal_fitness"]
        assert r["mean"] == float(np.mean(r["cell_fitness"]))
        assert r["worst"] == min(r["cell_fitness"])
    (g,) = summary["groups"]
    assert g["robots"] == 2 and len(g["by_cell"]) == 8
    assert (out / "rescore-stairs.png").stat().st_size > 0
    assert "modular-stairs-tiny" in (out / "rescore-tables.md").read_text()
    assert "grid mean" in capsys.readouterr().out
    # the report's modular page shows the stored copy: its table and a figure
    from evorobo_studies.modular import page

    monkeypatch.setattr(page, "ROBUST", out / "rescore-stored.json")
    monkeypatch.setattr(page, "ROBUST_RUNS", tmp_path / "none.json")
    (tmp_path / "fig").mkdir()
    sec = page.robust_block(tmp_path / "fig")
    assert not sec["errors"] and len(sec["figures"]) == 1
    assert sec["tables"][0]["rows"][0][1] == "modular-stairs-tiny"
    assert sec["tables"][0]["headers"][0] == "task"
    # the robust runs' re-score, where the package has one, follows as its own section
    monkeypatch.setattr(page, "ROBUST_RUNS", out / "rescore-stored.json")
    (tmp_path / "fig2").mkdir()
    both = page.robust_block(tmp_path / "fig2")
    assert not both["errors"] and len(both["figures"]) == 2
    titles = [t["title"] for t in both["tables"]]
    assert titles[0] == "Stored bests under perturbation"
    assert "Runs with the robust fitness, under perturbation" in titles
    assert len({f["file"] for f in both["figures"]}) == 2 and all(
        (tmp_path / "fig2" / f["file"]).stat().st_size > 0 for f in both["figures"])
    # a second command reads every robot back from its file: nothing is simulated again
    monkeypatch.setattr(rescore, "rescore_robot", lambda *a: pytest.fail("simulated again"))
    assert main(["study", "modular", "--rescore", "--task", "stairs", "--db", str(stored_db),
                 "--out", str(out), *GRID]) == 0
    assert json.loads((out / "rescore.json").read_text())["robots"] == robots


@pytest.mark.parametrize("sets,words", [
    (["task.robust_steps=[]"], "robust_steps: the list is empty"),
    (["task.robust_steps=[0.0035]"], "does not divide"),
    (["task.robust_frictions=[0.0]"], "friction must be > 0"),
    (["task.robust_poses=0"], "robust_poses: must be >= 1"),
])
def test_bad_grids_are_refused_with_nothing_written(stored_db, tmp_path, capsys, sets, words):
    out = tmp_path / "out"
    args = ["study", "modular", "--rescore", "--db", str(stored_db), "--out", str(out)]
    for s in sets:
        args += ["--set", s]
    assert main(args) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and words in err[0]
    assert not out.exists()


def test_nothing_to_rescore_is_an_error(tmp_path, capsys):
    assert main(["study", "modular", "--rescore", "--db", str(tmp_path / "none.db"),
                 "--out", str(tmp_path / "o")]) == 2
    assert "no robots to re-score" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


def test_a_robot_read_back_keeps_its_own_labels(stored_db, tmp_path):
    """Result files are named by body, task and grid, so the same robot in two groups shares
    one file: read back, each keeps its own group and label."""
    from evorobo_studies.modular.rescore import analysis as rescore

    sets = GRID[1::2]
    grid = rescore.grid_of(sets)
    (a, _) = rescore.robots_from_db(stored_db, ("stairs",), sets)
    twin = {**a, "group": "another group", "label": "run 7"}
    first = rescore.run_all([a], grid, tmp_path, progress=False)
    again = rescore.run_all([a, twin], grid, tmp_path, progress=False)
    assert len(list((tmp_path / "rescore").iterdir())) == 1
    assert again[0] == first[0]
    assert (again[1]["group"], again[1]["label"]) == ("another group", "run 7")
    assert again[1]["cells"] == again[0]["cells"]

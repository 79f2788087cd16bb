"""`evorobo study modular --hand-built` and `--step-study` on tiny budgets: determinism, resuming,
the summary, and bad input refused before anything is written."""

import json

import pytest

from evorobo.cli import main

pytest.importorskip("cma")

TINY = ["study", "modular", "--hand-built", "--bodies", "plane-leg1", "--budget", "24",
        "--runs", "2", "--set", "task.duration=1.0", "--set", "task.settle=0.2", "--no-media",
        "--quiet"]


def _runs(folder):
    return {p.name: json.loads(p.read_text()) for p in sorted((folder / "runs").glob("*.json"))}


def test_hand_built_runs_are_the_same_with_any_workers_and_resume(tmp_path, capsys,
                                                                  monkeypatch):
    a, b = tmp_path / "a", tmp_path / "b"
    assert main(TINY + ["--out", str(a)]) == 0
    import os

    env = os.environ.get("NUMBA_NUM_THREADS")
    assert main(TINY + ["--out", str(b), "--workers", "2"]) == 0
    # the workers' thread count is theirs: set here, it broke later Numba kernels in this
    # process ("Cannot set NUMBA_NUM_THREADS ... once the threads have been launched")
    assert os.environ.get("NUMBA_NUM_THREADS") == env
    ra, rb = _runs(a), _runs(b)
    assert sorted(ra) == ["plane-leg1-run0.json", "plane-leg1-run1.json"]
    for k in ra:
        assert ra[k]["best_fitness"] == rb[k]["best_fitness"]
        assert ra[k]["best_x"] == rb[k]["best_x"] and ra[k]["evaluations"] >= 24
    assert ra["plane-leg1-run0.json"]["best_x"] != ra["plane-leg1-run1.json"]["best_x"]
    s = json.loads((a / "handbuilt-summary.json").read_text())
    body = s["bodies"]["plane-leg1"]
    assert body["runs"] == 2 and body["fitness"]["n"] == 2
    assert body["rates"]["finding"]["method"] == "clopper-pearson"
    assert s["arenas"]["plane"]["random"]["fitness"]["n"] == 50
    assert "plane-leg1 (finding)" in (a / "handbuilt-tables.md").read_text()
    stored = json.loads((a / "handbuilt-stored.json").read_text())
    assert "descriptors" not in stored["bodies"]["plane-leg1"]
    for f in ("fitness", "curves", "bodies"):
        assert (a / f"handbuilt-plane-{f}.png").stat().st_size > 1000
    # the report's modular page shows the stored summary: table, bodies, a replay
    from evorobo_studies.modular.handbuilt import analysis as mh
    from evorobo_studies.modular.page import handbuilt_block

    monkeypatch.setattr(mh, "STORED", a / "handbuilt-stored.json")
    (tmp_path / "fig").mkdir()
    sec = handbuilt_block(tmp_path / "fig")
    assert not sec["errors"]
    rows = sec["tables"][0]["rows"]
    assert rows[0][1] == "hand-built: plane-leg1 (finding)" and rows[-1][1] == "random genomes"
    assert len(sec["figures"]) == 1 and sec["replays"][0]["kind"] == "modular"
    assert "hand-built plane-leg1" in sec["replays"][0]["title"]
    capsys.readouterr()
    # a rerun reads the finished runs back; --analyse only reads them
    before = (a / "runs" / "plane-leg1-run0.json").stat().st_mtime_ns
    assert main(TINY[:-1] + ["--out", str(a)]) == 0
    assert "2 already done, 0 to run" in capsys.readouterr().err
    assert (a / "runs" / "plane-leg1-run0.json").stat().st_mtime_ns == before
    assert main(TINY + ["--out", str(a), "--analyse"]) == 0
    # another budget is another job: --analyse finds nothing for it
    assert main(TINY + ["--out", str(a), "--analyse", "--budget", "36"]) == 2
    assert "no finished CMA-ES run" in capsys.readouterr().err


@pytest.mark.parametrize("extra,message", [
    (["--budget", "0"], "--budget"),
    (["--bodies", "nope"], "no hand-built body"),
    (["--bodies", "stairs-hook", "--task", "plane"], "not made for --task plane"),
    (["--set", "evolution.population=4"], "only task.KEY"),
    (["--set", "task.max_modules=5"], "exceed task.max_modules"),
    (["--step-study"], "choose one"),
    (["--runs", "0"], "--runs"),
    (["--evolved", "missing.json"], "--evolved"),
])
def test_bad_input_is_a_one_line_error_with_nothing_written(tmp_path, capsys, extra, message):
    out = tmp_path / "out"
    assert main(["study", "modular", "--hand-built", "--out", str(out), *extra]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1
    assert not out.exists()


def test_other_refusals(tmp_path, capsys, monkeypatch):
    f = tmp_path / "file"
    f.write_text("x")
    assert main(["study", "modular", "--hand-built", "--out", str(f)]) == 2
    assert main(["study", "modular", "--budget", "10"]) == 2
    assert "only with --hand-built" in capsys.readouterr().err
    import sys

    monkeypatch.setitem(sys.modules, "cma", None)  # pycma not installed
    assert main(["study", "modular", "--hand-built", "--out", str(tmp_path / "o")]) == 2
    assert "pip install 'evorobo[cmaes]'" in capsys.readouterr().err


def test_step_study_runs_each_robot_at_each_step(tmp_path, capsys):
    a = tmp_path / "h"
    assert main(TINY + ["--out", str(a), "--runs", "1"]) == 0
    out = tmp_path / "steps"
    assert main(["study", "modular", "--step-study", "--task", "plane", "--runs", "3",
                 "--set", "task.duration=1.0", "--set", "task.settle=0.2", "--out", str(out),
                 "--evolved", str(a / "handbuilt-summary.json"), "--quiet"]) == 0
    res = json.loads((out / "step-study.json").read_text())
    assert res["steps"] == [0.001, 0.002, 0.004, 0.005]
    groups = {g["group"]: g for g in res["groups"]}
    assert groups["random genomes"]["robots"] == 3 and groups["hand-built"]["robots"] == 1
    e = groups["random genomes"]["by_step"]["0.004"]
    assert e["mean_abs_change_vs_0.002"] >= 0 and e["finding_same_as_default"] <= 3
    assert (out / "step-study.png").stat().st_size > 1000
    assert "| plane | hand-built (1) | 4 |" in capsys.readouterr().out
    assert main(["study", "modular", "--step-study", "--set", "task.timestep=0.004",
                 "--out", str(tmp_path / "x")]) == 2


def test_hand_built_under_the_robust_fitness(tmp_path):
    """CMA-ES on the robust fitness: each run's best is kept with its robust score and worst
    cell, which the task's robust runner gives again for the stored robot; the summary scores
    every robot (random, evolved, hand-built) the same way."""
    import numpy as np

    from evorobo.tasks.modular.body import Body
    from evorobo.tasks.modular.robust import run_cells
    from evorobo.tasks.modular.task import TaskConfig
    from evorobo_studies.modular.handbuilt.analysis import task_section

    out = tmp_path / "r"
    sets = ["--set", "task.robust=true", "--set", "task.robust_design=latin"]
    args = ["study", "modular", "--hand-built", "--bodies", "plane-pinwheel", "--budget", "12",
            "--runs", "1", "--set", "task.duration=1.0", "--set", "task.settle=0.2",
            "--no-media", "--quiet"]
    assert main(args + sets + ["--out", str(out)]) == 0
    (run,) = _runs(out).values()
    task = TaskConfig(**task_section("plane", ["task.duration=1.0", "task.settle=0.2",
                                               "task.robust=true", "task.robust_design=latin"]))
    _, outs = run_cells(Body.from_json(run["body"]), task.spec, task.episode, task.robust_set)
    assert len(outs) == 3
    assert run["best_fitness"] == float(np.mean([o.fitness for o in outs]))
    assert run["best_worst"] == min(o.fitness for o in outs)
    s = json.loads((out / "handbuilt-summary.json").read_text())
    d = s["bodies"]["plane-pinwheel"]["descriptors"][0]
    assert d["fitness"] == run["best_fitness"] and "nominal_fitness" in d and "worst" in d

"""`evorobo run/status/export` end to end on the ant task, and bad configs: a one-line error
naming the key, exit status 2, and no database created or changed."""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from evorobo.cli import main
from evorobo.runs.batch import run_experiment
from evorobo.runs.store import Store
from evorobo.tasks.resolve import load_config
from tests.runs.helpers import assert_same_results

ROOT = Path(__file__).resolve().parents[2]
CONFIG = Path(__file__).with_name("ant.toml")
SMALL = ["--set", "evolution.generations=6", "--set", "evolution.population=60", "--runs", "3"]

BAD_SETS = [
    ("evolution.populaton=50", "evolution.populaton"),  # unknown key
    ("evolution.population='many'", "evolution.population"),  # wrong type
    ("evolution.population=1", "evolution.population"),  # out of range
    ("evolution.crossover=1.5", "evolution.crossover"),
    ("task.steps=-3", "task.steps"),
    ("task.kind=nope", "task.kind"),
    ("experiment.seed=-1", "experiment.seed"),
    ("nosection.key=1", "nosection"),
]


def _one_line_error(capsys, key):
    err = capsys.readouterr().err
    assert err.startswith("evorobo: error: ") and err.count("\n") == 1, err
    assert key in err, err
    return err


@pytest.fixture
def existing(tmp_path):
    """A database holding a finished small batch, and its bytes."""
    db = tmp_path / "have.db"
    assert main(["run", str(CONFIG), "--db", str(db), "--quiet", *SMALL]) == 0
    return db, db.read_bytes()


@pytest.mark.parametrize("override,key", BAD_SETS)
def test_bad_override_no_database(tmp_path, capsys, override, key):
    db = tmp_path / "x.db"
    assert main(["run", str(CONFIG), "--db", str(db), "--set", override]) == 2
    _one_line_error(capsys, key)
    assert not db.exists() and not list(tmp_path.iterdir())


@pytest.mark.parametrize("text,key", [
    ("[experiment\nname = 'x'\n", "line 1"),  # malformed TOML: names where
    ("[task]\nkind = 'ant'\n[evolution]\npopulaton = 50\n", "evolution.populaton"),
    ("[task]\nkind = 'ant'\n[evolution]\npopulation = '50'\n", "evolution.population"),
    ("[task]\nkind = 'ant'\n[evolution]\ngenerations = 0\n", "evolution.generations"),
    ("[task]\nkind = 'ant'\nsteps = 2.5\n", "task.steps"),
])
def test_bad_file_leaves_existing_database_unchanged(existing, tmp_path, capsys, text, key):
    db, before = existing
    cfg = tmp_path / "bad.toml"
    cfg.write_text(text)
    assert main(["run", str(cfg), "--db", str(db)]) == 2
    _one_line_error(capsys, key)
    assert db.read_bytes() == before
    assert not Path(str(db) + "-wal").exists()


def test_bad_arguments(tmp_path, capsys):
    db = tmp_path / "a.db"
    for args, key in [(["--runs", "0"], "--runs"), (["--workers", "0"], "--workers"),
                      (["--scheduler", "tcp://127.0.0.1:1"], "--scheduler")]:
        assert main(["run", str(CONFIG), "--db", str(db), *args]) == 2
        _one_line_error(capsys, key)
    assert main(["run", str(tmp_path / "none.toml"), "--db", str(db)]) == 2
    _one_line_error(capsys, "no such config file")
    assert not db.exists()


def test_exit_status_through_the_command_line(tmp_path):
    db = tmp_path / "c.db"
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src"))
    p = subprocess.run([sys.executable, "-m", "evorobo", "run", str(CONFIG), "--db", str(db),
                        "--set", "evolution.tournament_size=zero"], cwd=tmp_path, env=env,
                       capture_output=True, text=True, timeout=60)
    assert p.returncode == 2 and p.stdout == ""
    assert p.stderr.count("\n") == 1 and "evolution.tournament_size" in p.stderr
    assert not db.exists() and not (tmp_path / "results").exists()


def test_run_status_export_end_to_end(existing, tmp_path, capsys):
    from evorobo.tasks.ant.kernel import run_programs
    from evorobo.tasks.ant.programs import parse_program
    from evorobo.tasks.ant.trails import load_trail

    db, before = existing
    capsys.readouterr()
    # running the same command again does nothing (all done) and changes no result
    assert main(["run", str(CONFIG), "--db", str(db), "--quiet", *SMALL]) == 0
    assert capsys.readouterr().out == ""
    assert main(["status", "--db", str(db), "--json"]) == 0
    st = json.loads(capsys.readouterr().out)["experiments"]
    assert [(e["experiment"], e["runs"], e["done"]) for e in st] == [("ant-small", 3, 3)]

    out = tmp_path / "runs.json"
    assert main(["export", "--db", str(db), "--format", "json", "--out", str(out)]) == 0
    recs = json.loads(out.read_text())
    assert [r["index"] for r in recs] == [0, 1, 2] and all(r["seed"] == 11 for r in recs)
    trail = load_trail("santafe")
    for r in recs:
        assert set(r) >= {"index", "seed", "best_fitness", "first_success_generation",
                          "best_text"}
        # the exported text is the best program: evaluating it again gives its fitness
        code = parse_program(r["best_text"])
        food, _ = run_programs(code[None, :], np.array([len(code)]), trail, 400)
        assert food[0] == r["best_fitness"]
        assert r["first_success_generation"] is None or r["best_fitness"] == trail.food

    # same result as a direct call of the Python API with one segment per run
    cfg = load_config(CONFIG, ["evolution.generations=6", "evolution.population=60",
                               "experiment.runs=3"])
    ref = tmp_path / "ref.db"
    run_experiment(cfg, ref, quiet=True, segment_generations=100)
    assert_same_results(ref, db)
    with Store(db) as s:
        g = s.generations()
    assert len(g) == 3 * 6 and set(g["generation"]) == set(range(6))


def test_default_database_under_results(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["run", str(CONFIG), "--quiet", "--set", "evolution.generations=2",
                 "--set", "evolution.population=20", "--runs", "1"]) == 0
    assert (tmp_path / "results" / "evorobo.db").is_file()


def test_same_name_other_config_refused_database_unchanged(existing, capsys):
    db, before = existing
    assert main(["run", str(CONFIG), "--db", str(db), *SMALL,
                 "--set", "evolution.tournament_size=3"]) == 2
    err = _one_line_error(capsys, "experiment.name")
    assert "different config" in err
    assert db.read_bytes() == before

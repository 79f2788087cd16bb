"""A user's own task code is part of an experiment's provenance: its source hash
(the whole package for a task in a package) and, for an installed package (an entry point),
its distribution and version. Resuming with other code is refused, naming what changed, unless
`--allow-changed-code`, which is recorded (status, report). The direction of fitness is stored
with the experiment, so the report knows it where the task cannot be imported."""

from __future__ import annotations

import json
import os
import sqlite3
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from evorobo.runs import provenance
from tests.runs.test_signals import ENV, ROOT

TASK = textwrap.dedent("""
    import numpy as np
    import evorobo

    def score(x):
        return float(np.sum(x ** 2))  # EDIT

    task = evorobo.function_task(score, genome="vector", maximize=False, length=3,
                                 low=-1.0, high=1.0)
""")
CONFIG = textwrap.dedent("""
    [experiment]
    name = "mine"
    seed = 3
    [task]
    kind = "KIND"
    [evolution]
    population = 20
    generations = 3
""")


def cli(*args, cwd, env=None):
    return subprocess.run([sys.executable, "-m", "evorobo", *map(str, args)], cwd=cwd,
                          env=env or ENV, capture_output=True, text=True, timeout=120)


@pytest.fixture
def own(tmp_path):
    (tmp_path / "mytask.py").write_text(TASK)
    cfg = tmp_path / "mine.toml"
    cfg.write_text(CONFIG.replace("KIND", "mytask"))
    return tmp_path, cfg


def events(db):
    con = sqlite3.connect(db)
    try:
        return [json.loads(d) for (d,) in con.execute("SELECT data FROM provenance ORDER BY id")]
    finally:
        con.close()


def test_editing_ones_task_between_runs_is_refused_then_allowed_and_recorded(own):
    folder, cfg = own
    db = folder / "r.db"
    r = cli("run", cfg, "--db", db, "--quiet", "--runs", "2", cwd=folder)
    assert r.returncode == 0, r.stderr
    code = events(db)[0]["code"]["task"]
    assert code["module"] == "mytask" and code["file"] == str(folder / "mytask.py")
    assert len(code["sha256"]) == 64
    task = folder / "mytask.py"
    task.write_text(TASK.replace("np.sum(x ** 2))  # EDIT", "np.sum(np.abs(x)))"))
    r = cli("run", cfg, "--db", db, "--quiet", "--runs", "3", cwd=folder)
    assert r.returncode == 2 and r.stderr.count("\n") == 1, r.stderr
    assert "mytask" in r.stderr and "sha256" in r.stderr and "--allow-changed-code" in r.stderr
    con = sqlite3.connect(db)
    assert con.execute("SELECT COUNT(*) FROM runs").fetchone()[0] == 2  # nothing added
    con.close()
    r = cli("run", cfg, "--db", db, "--quiet", "--runs", "2", cwd=folder)
    assert r.returncode == 0, r.stderr  # nothing left to run: nothing measured by other code
    r = cli("run", cfg, "--db", db, "--quiet", "--runs", "3", "--allow-changed-code",
            cwd=folder)
    assert r.returncode == 0, r.stderr
    last = events(db)[-1]
    assert last["changed_code"] and "sha256" in last["changed_code"][0]
    assert "--allow-changed-code" in last["command"]
    r = cli("run", cfg, "--db", db, "--quiet", "--runs", "4", cwd=folder)  # same code as last
    assert r.returncode == 0, r.stderr
    r = cli("status", "--db", db, "--json", cwd=folder)
    exp = json.loads(r.stdout)["experiments"][0]
    assert exp["resumed_with_other_code"] is True and exp["done"] == 4
    r = cli("report", "--db", db, "--out", folder / "site", cwd=folder)
    assert r.returncode == 0, r.stderr
    page = (folder / "site" / "exp-mine.html").read_text()
    assert "resumed with other task code" in page and code["sha256"][:12] in page


def test_a_package_task_is_hashed_whole(tmp_path):
    pkg = tmp_path / "mypkg"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "fitness.py").write_text("def f(x):\n    return float(sum(x))\n")
    (pkg / "task.py").write_text(textwrap.dedent("""
        import evorobo
        from mypkg.fitness import f
        task = evorobo.function_task(f, genome="vector", length=2)
    """))
    sys.path.insert(0, str(tmp_path))
    try:
        import mypkg.task

        before = provenance.code_hashes([("task", mypkg.task)])["task"]
        assert before["files"] == 3 and before["module"] == "mypkg.task"
        (pkg / "fitness.py").write_text("def f(x):\n    return float(max(x))\n")
        after = provenance.code_hashes([("task", mypkg.task)])["task"]
        (change,) = provenance.code_changes({"task": before}, {"task": after})
        assert "mypkg.task" in change and "sha256" in change
    finally:
        sys.path.remove(str(tmp_path))
        for m in [m for m in sys.modules if m == "mypkg" or m.startswith("mypkg.")]:
            del sys.modules[m]


def _dist(site: Path, version: str) -> None:
    info = site / "mytasks-dist.dist-info"
    info.mkdir(exist_ok=True)
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: mytasks\nVersion: {version}\n")
    (info / "top_level.txt").write_text("mytasks\n")
    (info / "entry_points.txt").write_text("[evorobo.tasks]\nmy_ep = mytasks.task:task\n")


def test_an_entry_point_task_records_its_distribution(tmp_path):
    site = tmp_path / "site"
    (site / "mytasks").mkdir(parents=True)
    (site / "mytasks" / "__init__.py").write_text("")
    (site / "mytasks" / "task.py").write_text(TASK)
    _dist(site, "1.0")
    env = dict(ENV, PYTHONPATH=f"{ROOT / 'src'}{os.pathsep}{site}")
    cfg = tmp_path / "ep.toml"
    cfg.write_text(CONFIG.replace("KIND", "my_ep").replace('"mine"', '"ep"'))
    db = tmp_path / "ep.db"
    r = cli("run", cfg, "--db", db, "--quiet", "--runs", "1", cwd=tmp_path, env=env)
    assert r.returncode == 0, r.stderr
    code = events(db)[0]["code"]["task"]
    assert (code["module"], code["distribution"], code["version"]) == ("mytasks.task",
                                                                       "mytasks", "1.0")
    _dist(site, "1.1")  # a new release, the same source
    r = cli("run", cfg, "--db", db, "--quiet", "--runs", "2", cwd=tmp_path, env=env)
    assert r.returncode == 2 and "mytasks 1.0, now mytasks 1.1" in r.stderr, r.stderr


def test_built_in_tasks_are_named_not_hashed(tmp_path):
    from evorobo.tasks.resolve import load_config

    config = load_config(ROOT / "tests" / "runs" / "ant.toml")
    assert provenance.task_code(config) == {"task": {"module": "evorobo.tasks.ant.task",
                                                     "part_of": "evorobo"}}


# -- the direction of fitness ---------------------------------------------------------------------
def test_the_report_reads_the_stored_direction_when_the_task_is_gone(own):
    folder, cfg = own
    db = folder / "r.db"
    assert cli("run", cfg, "--db", db, "--quiet", "--runs", "3", cwd=folder).returncode == 0
    con = sqlite3.connect(db)
    assert con.execute("SELECT maximize FROM experiments").fetchone()[0] == 0  # lower is better
    best = con.execute("SELECT idx, best_fitness FROM runs ORDER BY best_fitness").fetchall()
    con.close()
    elsewhere = folder / "elsewhere"
    elsewhere.mkdir()
    (folder / "mytask.py").rename(elsewhere / "mytask.py")  # the task is not importable now
    r = cli("report", "--db", db, "--out", folder / "site", cwd=folder)
    assert r.returncode == 0, r.stderr
    page = (folder / "site" / "exp-mine.html").read_text()
    assert "lower is better" in page and "direction unknown" not in page
    assert f"best run: run {best[0][0]} " in page  # the lowest, not the highest


def test_old_databases_get_their_direction_when_migrated(own):
    folder, cfg = own
    db = folder / "old.db"
    assert cli("run", cfg, "--db", db, "--quiet", "--runs", "3", cwd=folder).returncode == 0
    con = sqlite3.connect(db)  # what a version-2 evorobo wrote: no direction stored
    con.execute("ALTER TABLE experiments DROP COLUMN maximize")
    con.execute("UPDATE meta SET value = '2' WHERE key = 'schema_version'")
    con.commit()
    con.close()
    r = cli("report", "--db", db, "--out", folder / "site", cwd=folder)  # read as it is
    assert r.returncode == 0 and "lower is better" in (folder / "site" / "exp-mine.html"
                                                       ).read_text()
    # any command that writes migrates it, reading the direction from the task
    assert cli("run", cfg, "--db", db, "--quiet", "--runs", "3", cwd=folder).returncode == 0
    con = sqlite3.connect(db)
    assert con.execute("SELECT value FROM meta WHERE key = 'schema_version'").fetchone() == ("3",)
    assert con.execute("SELECT maximize FROM experiments").fetchone() == (0,)
    con.execute("UPDATE experiments SET maximize = NULL")  # a task that could not be read then
    con.commit()
    con.close()
    (folder / "mytask.py").unlink()
    r = cli("report", "--db", db, "--out", folder / "site2", cwd=folder)
    assert r.returncode == 0, r.stderr
    page = (folder / "site2" / "exp-mine.html").read_text()
    assert "direction unknown" in page and "best run:" not in page  # never guessed

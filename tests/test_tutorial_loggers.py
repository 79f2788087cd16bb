"""docs/tutorial.md section 15 and docs/loggers.md as written, from an empty folder with the
tutorial's reach task: a stopping callback with TensorBoard and MLflow loggers, `status` naming
the stop, `evorobo log` into W&B (offline) and TensorBoard equal to the live loggers, the
loggers page's examples (a watching callback, the three loggers, a CSV logger of one's own)."""

import csv
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from evorobo.cli import main
from tests.helpers_docs import tutorial_files, write_tutorial_files
from tests.loggers import readers

ROOT = Path(__file__).resolve().parents[1]
LOGGERS = ROOT / "docs" / "loggers.md"


def folder(tmp_path, *names):
    files = tutorial_files()
    write_tutorial_files({n: files[n] for n in ("reach.py", "reach.toml", *names)}, tmp_path)


def run_script(tmp_path, name):
    out = subprocess.run([sys.executable, name], cwd=tmp_path, capture_output=True, text=True,
                         timeout=200)
    assert out.returncode == 0, out.stderr
    return out.stdout


def cli(capsys, *args):
    capsys.readouterr()
    assert main(list(args)) == 0
    return capsys.readouterr()


@pytest.mark.timeout(240)
def test_tutorial_callbacks_and_trackers(tmp_path, capsys, monkeypatch):
    folder(tmp_path, "reach_track.py")
    run_script(tmp_path, "reach_track.py")
    monkeypatch.chdir(tmp_path)
    said = cli(capsys, "status", "--db", "results/tracked.db").out
    assert "reach-tracked: runs stopped 3 by callback" in said  # as the tutorial's comment says
    tb = readers.tensorboard("tb")
    assert set(tb) == {("reach-tracked", r) for r in range(3)}
    assert set(readers.mlflow("mlruns")) == set(tb)
    cli(capsys, "log", "--db", "results/tracked.db", "--to", "wandb", "wandb-runs", "--quiet")
    wb = readers.wandb("wandb-runs")
    assert set(wb) == set(tb)
    for key, series in tb.items():
        assert series["best"][-1][1] < 1e-5 and set(series) == set(wb[key])
        for name, points in series.items():
            assert [s for s, _ in points] == [s for s, _ in wb[key][name]]
            assert np.array_equal(np.float32([v for _, v in points]),
                                  np.float32([v for _, v in wb[key][name]]))


def blocks(kind: str) -> list[str]:
    return [m.group(2) for m in re.finditer(r"^```(\w*)\n(.*?)^```", LOGGERS.read_text(),
                                             re.S | re.M) if m.group(1) == kind]


@pytest.fixture
def in_folder(tmp_path, monkeypatch):
    """The tutorial's reach task in an empty folder, run from it in this process (as in a
    notebook); its module forgotten after."""
    import importlib.metadata

    from evorobo.tasks import resolve

    folder(tmp_path)
    monkeypatch.chdir(tmp_path)
    monkeypatch.syspath_prepend(str(tmp_path))
    found = importlib.metadata.packages_distributions()  # read once, not at each run
    monkeypatch.setattr(importlib.metadata, "packages_distributions", lambda: found)
    yield tmp_path
    sys.modules.pop("reach", None)
    resolve._PROBLEMS.clear()


@pytest.mark.timeout(240)
def test_loggers_page_examples(in_folder, capsys):
    code = blocks("python")
    assert len(code) == 3
    for k, text in enumerate(code):
        exec(compile(text, f"{LOGGERS}:block{k}", "exec"), {"__name__": "__snippet__"})
    printed = capsys.readouterr().out
    assert printed.count("reach-watched run 0 generation ") == 6  # 0..5, then Stop
    import evorobo

    with evorobo.Store("results/watched.db", readonly=True) as s:
        assert list(s.runs()["generations_run"]) == [6, 6]
    # the three loggers, live
    live = readers.tensorboard("tb")
    assert set(live) == {("reach-logged", 0), ("reach-logged", 1)}
    assert set(readers.mlflow("mlruns")) == set(readers.wandb("wandb-runs")) == set(live)
    # the CSV logger of one's own: a row per generation and number
    with evorobo.Store("results/csv.db", readonly=True) as s:
        gens = s.generations()
    rows = list(csv.DictReader(open("reach.csv")))
    best = [float(r["value"]) for r in rows if r["name"] == "best" and r["run"] == "0"]
    assert best == list(gens[gens["run"] == 0]["best"])
    # `evorobo log`, as the page writes it: the same as the live loggers
    shell = [ln.split() for b in blocks("") for ln in b.splitlines()
             if ln.startswith("evorobo log ")]
    assert len(shell) == 3
    for words in shell:
        cli(capsys, *words[1:])
    assert readers.tensorboard("tb-replayed") == live
    assert readers.mlflow("mlruns-replayed") == readers.mlflow("mlruns")
    assert readers.wandb("wandb-replayed") == readers.wandb("wandb-runs")

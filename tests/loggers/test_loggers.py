"""The loggers against their real libraries: a CMA-ES experiment logged live to TensorBoard, MLflow
(a local file store) and W&B (offline), read back with each library's reader, holds each
generation's stored numbers (sigma among them); `evorobo log` of the stored runs writes the same
values; bad input is one line, exit 2, nothing written."""

import os
import sqlite3
import sys

import numpy as np
import pytest

import evorobo
from evorobo.cli import main
from evorobo.errors import UserError
from evorobo.loggers import MLflowLogger, TensorBoardLogger, WandbLogger, make_logger, scalars
from evorobo.runs.store import Store
from tests.loggers import readers

pytest.importorskip("cma")
os.environ["WANDB_MODE"] = "offline"  # never the network, whatever the logger is given


def sphere(x):
    return float(np.sum((x - 0.3) ** 2))


TASK = evorobo.function_task(sphere, maximize=False, length=3, low=-1.0, high=1.0)
RAW = {"experiment": {"name": "lg", "runs": 2, "seed": 2}, "task": {"kind": TASK},
       "evolution": {"strategy": "cmaes", "generations": 5}, "strategy": {"sigma": 0.3}}
READ = {"tensorboard": readers.tensorboard, "mlflow": readers.mlflow, "wandb": readers.wandb}


@pytest.fixture(scope="module")
def logged(tmp_path_factory):
    """The experiment run with the three loggers live, then replayed by `evorobo log`."""
    root = tmp_path_factory.mktemp("loggers")
    db = root / "lg.db"
    live = {"tensorboard": TensorBoardLogger(root / "live-tb"),
            "mlflow": MLflowLogger(root / "live-ml"),
            "wandb": WandbLogger(root / "live-wb", project="evorobo-tests")}
    evorobo.run_experiment(RAW, db, quiet=True, callbacks=list(live.values()))
    where = {"tensorboard": "live-tb", "mlflow": "live-ml", "wandb": "live-wb"}
    for tracker in READ:
        assert main(["log", "--db", str(db), "--to", tracker, str(root / f"replay-{tracker}"),
                     "--quiet"]) == 0
    return root, db, {t: READ[t](root / where[t]) for t in READ}, \
        {t: READ[t](root / f"replay-{t}") for t in READ}


def expected(db) -> dict:
    """{(experiment, run): {name: [(step, value)]}} from the store's own tables."""
    with Store(db, readonly=True) as s:
        gens, metrics = s.generations(), s.metrics()
    out: dict = {}
    for g in gens.to_dict("records"):
        m = metrics[(metrics["run"] == g["run"]) & (metrics["generation"] == g["generation"])]
        rec = {**g, "metrics": dict(zip(m["name"], m["value"]))}
        for k, v in scalars(rec).items():
            out.setdefault((g["experiment"], int(g["run"])), {}).setdefault(k, []).append(
                (int(g["generation"]), v))
    return out


@pytest.mark.parametrize("tracker", sorted(READ))
def test_live_logger_holds_the_stored_numbers(logged, tracker):
    _, db, live, _ = logged
    want = expected(db)
    got = live[tracker]
    assert set(got) == {("lg", 0), ("lg", 1)} == set(want)
    for key, series in want.items():
        assert {"best", "mean", "median", "worst", "evaluations", "sigma"} <= set(series)
        assert set(got[key]) == set(series), (tracker, key)
        for name, points in series.items():
            steps, values = zip(*sorted(got[key][name]))
            assert list(steps) == [p[0] for p in points] == list(range(5))
            if tracker == "tensorboard":  # TensorBoard's scalars are float32
                assert np.array_equal(np.float32(values), np.float32([p[1] for p in points]))
            else:
                assert list(values) == [p[1] for p in points], (tracker, key, name)


@pytest.mark.parametrize("tracker", sorted(READ))
def test_evorobo_log_writes_what_the_live_logger_wrote(logged, tracker):
    _, _, live, replayed = logged
    assert replayed[tracker] == live[tracker]


def test_evorobo_log_picks_experiments_and_bad_input_is_one_line(logged, tmp_path, capsys,
                                                                 monkeypatch):
    _, db, _, _ = logged

    def fails(*args, match):
        capsys.readouterr()
        assert main(list(args)) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and match in err, err
        assert not (tmp_path / "out").exists()

    out = str(tmp_path / "out")
    fails("log", "--db", str(db), "--to", "neptune", out, match="unknown tracker 'neptune'")
    fails("log", "--db", str(tmp_path / "none.db"), "--to", "tensorboard", out,
          match="no such database")
    bad = tmp_path / "bad.db"
    bad.write_bytes(b"not a database at all" * 100)
    fails("log", "--db", str(bad), "--to", "tensorboard", out, match=str(bad))
    fails("log", "--db", str(db), "--to", "mlflow", out, "--experiment", "nope",
          match="no experiment named 'nope'")
    fails("log", "--db", str(db), "--to", "mlflow", "nosuch://x", match="--to mlflow "
          "nosuch://x: mlflow failed: Unsupported")  # the tracker's own error, in one line
    for tracker, lib in (("tensorboard", "tensorboard"), ("mlflow", "mlflow"),
                         ("wandb", "wandb")):
        monkeypatch.setitem(sys.modules, lib, None)  # as if not installed
        fails("log", "--db", str(db), "--to", tracker, out,
              match=f"pip install 'evorobo[{tracker}]'")
        with pytest.raises(UserError, match=f"pip install 'evorobo\\[{tracker}\\]'"):
            make_logger(tracker, tmp_path / "live")
        monkeypatch.delitem(sys.modules, lib)
    assert main(["log", "--db", str(db), "--to", "tensorboard", out, "--experiment", "lg",
                 "--quiet"]) == 0
    assert set(readers.tensorboard(out)) == {("lg", 0), ("lg", 1)}
    with sqlite3.connect(db) as con:  # the database was only read
        assert con.execute("SELECT COUNT(*) FROM generations").fetchone()[0] == 10

"""Per-generation callbacks in `evorobo.run_experiment`, `run_segment` and `evorobo.AskTell`:
called once per generation with the stored record and the run; `evorobo.Stop` ends a run with
the reason "callback" (stored, shown by `status` and the report), the same stored run whatever
the workers or the checkpoint interval; a callback that raises ends the call in one line, the
run resumable, and resumed it equals an uninterrupted run; callbacks are not part of the
experiment."""

import json
import shutil

import numpy as np
import pytest

import evorobo
from evorobo.errors import UserError
from evorobo.runs.store import Store
from evorobo.tasks.resolve import resolve_config, run_segment


def sphere(x):
    return float(np.sum((x - 0.3) ** 2))


TASK = evorobo.function_task(sphere, maximize=False, length=3, low=-1.0, high=1.0)
RAW = {"experiment": {"name": "cb", "runs": 2, "seed": 3}, "task": {"kind": TASK},
       "evolution": {"population": 12, "generations": 7, "mutation": 0.6, "crossover": 0.3}}


@pytest.fixture(scope="module", autouse=True)
def installed_once():
    """The installed distributions read once for the module, not at each run_experiment (the
    provenance's scan of the environment; the same answer, a second less per call)."""
    import importlib.metadata

    found = importlib.metadata.packages_distributions()
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(importlib.metadata, "packages_distributions", lambda: found)
        yield


class Recorder:
    def __init__(self, stop_at=None, raise_at=None):
        self.calls, self.ended, self.closed = [], [], 0
        self.stop_at, self.raise_at = stop_at, raise_at

    def __call__(self, record, run):
        self.calls.append((record, run))
        if (run.run, record["generation"]) == self.raise_at:
            raise ValueError("bad\nthing")
        if (run.run, record["generation"]) == self.stop_at:
            return evorobo.Stop("enough")
        return None

    def run_ended(self, run):
        self.ended.append((run.run, run.generation))

    def close(self):
        self.closed += 1


def stored(db):
    """Everything a run stores that does not depend on the clock."""
    with Store(db, readonly=True) as s:
        gens = s.generations().drop(columns="experiment")
        elites = s.elites().drop(columns="experiment")
        metrics = s.metrics().drop(columns="experiment")
        ckpt = s.con.execute("SELECT c.meta, c.arrays FROM checkpoints c JOIN runs r "
                             "ON r.id = c.run ORDER BY r.idx").fetchall()
        runs = s.runs()[["index", "status", "best_fitness", "first_success_generation",
                         "generations_run", "evaluations", "best_genome"]]
        hashes = list(s.experiments()["config_hash"])
    return gens, elites, metrics, ckpt, runs, hashes


def same(a, b):
    for x, y in zip(stored(a), stored(b)):
        if hasattr(x, "equals"):
            assert x.equals(y), (x, y)
        else:
            assert x == y


@pytest.fixture(scope="module")
def plain(tmp_path_factory):
    """The experiment run without callbacks (what every other way must store)."""
    db = tmp_path_factory.mktemp("plain") / "plain.db"
    evorobo.run_experiment(RAW, db, quiet=True)
    return db


def test_called_once_per_generation_with_the_stored_record(tmp_path):
    rec = Recorder()
    evorobo.run_experiment(RAW, tmp_path / "a.db", quiet=True, callbacks=[rec],
                           segment_generations=3)
    assert rec.closed == 1 and sorted(rec.ended) == [(0, 6), (1, 6)]
    with Store(tmp_path / "a.db", readonly=True) as s:
        gens = s.generations()
    assert len(rec.calls) == len(gens) == 14
    for r in (0, 1):
        mine = [(c[0], c[1]) for c in rec.calls if c[1].run == r]
        rows = gens[gens["run"] == r].to_dict("records")
        assert [m[0]["generation"] for m in mine] == list(range(7))
        best = None
        for (record, run), row in zip(mine, rows):
            for k in ("generation", "evaluations", "best", "mean", "median", "worst"):
                assert record[k] == row[k], k
            assert record["metrics"] == {}
            best = row["best"] if best is None else min(best, row["best"])
            assert (run.experiment, run.generation, run.evaluations) == \
                ("cb", row["generation"], row["evaluations"])
            assert run.best_so_far == best and run.maximize is False


def test_callbacks_are_not_part_of_the_experiment(tmp_path, plain):
    evorobo.run_experiment(RAW, tmp_path / "a.db", quiet=True, callbacks=[Recorder()])
    same(tmp_path / "a.db", plain)
    shutil.copy(plain, tmp_path / "b.db")
    # more runs of the same experiment, with another callback: accepted, resumed
    more = {**RAW, "experiment": {**RAW["experiment"], "runs": 3}}
    evorobo.run_experiment(more, tmp_path / "b.db", quiet=True, callbacks=[lambda r, s: None])
    with Store(tmp_path / "b.db", readonly=True) as s:
        assert len(s.runs()) == 3 and len(s.experiments()) == 1


def test_stop_is_the_reason_stored_and_shown(tmp_path, capsys):
    db = tmp_path / "s.db"
    rec = Recorder(stop_at=(1, 3))
    evorobo.run_experiment(RAW, db, quiet=True, callbacks=[rec])
    assert sorted(rec.ended) == [(0, 6), (1, 3)]
    with Store(db, readonly=True) as s:
        runs = s.runs()
        meta = json.loads(s.con.execute("SELECT c.meta FROM checkpoints c JOIN runs r ON "
                                        "r.id = c.run WHERE r.idx = 1").fetchone()[0])
    assert list(runs["status"]) == ["done", "done"]
    assert list(runs["generations_run"]) == [7, 4]
    assert meta["stops"]["reason"] == "callback" and meta["finished"] is True

    def cli(*args):
        from evorobo.cli import main

        capsys.readouterr()
        assert main(list(args)) == 0
        return capsys.readouterr().out

    status = json.loads(cli("status", "--db", str(db), "--json"))
    assert status["experiments"][0]["stopped"] == {"callback": 1}
    assert "cb: runs stopped 1 by callback" in cli("status", "--db", str(db))
    evorobo.build_report(db, tmp_path / "report")
    page = next((tmp_path / "report").glob("exp-cb*.html")).read_text()
    assert "Runs ended before their last generation: 1 by a callback" in page


@pytest.mark.timeout(120)
def test_a_stop_gives_the_same_run_whatever_the_workers_and_segments(tmp_path):
    evorobo.run_experiment(RAW, tmp_path / "one.db", quiet=True,
                           callbacks=[Recorder(stop_at=(0, 4))])
    for name, workers, seg in (("two", 2, 2), ("each", 1, 1)):
        rec = Recorder(stop_at=(0, 4))
        evorobo.run_experiment(RAW, tmp_path / f"{name}.db", quiet=True, workers=workers,
                               segment_generations=seg, callbacks=[rec])
        same(tmp_path / "one.db", tmp_path / f"{name}.db")
        # each generation seen once, although the stopped segment was computed again
        seen = [(run.run, r["generation"]) for r, run in rec.calls]
        assert sorted(seen) == sorted(set(seen)) and (0, 5) not in seen


def test_a_raising_callback_is_one_line_and_the_run_resumes(tmp_path, plain):
    db = tmp_path / "r.db"
    rec = Recorder(raise_at=(0, 3))
    with pytest.raises(UserError) as err:
        evorobo.run_experiment(RAW, db, quiet=True, callbacks=[rec], segment_generations=2)
    msg = str(err.value)
    assert "\n" not in msg
    assert msg.startswith("experiment 'cb', run 0, generation 3: callback 'Recorder' raised "
                          "ValueError: bad thing; generations 2-3 of the run were not stored")
    assert "the run is resumable" in msg and rec.closed == 1
    with Store(db, readonly=True) as s:
        gens = s.generations()
        assert list(gens[gens["run"] == 0]["generation"]) == [0, 1]  # nothing half-written
    assert "ValueError: bad" in (tmp_path / "r-errors.log").read_text()
    evorobo.run_experiment(RAW, db, quiet=True)  # without the faulty callback: resumed
    same(db, plain)


def test_bad_callbacks_are_one_line(tmp_path):
    with pytest.raises(UserError, match=r"^callbacks: a list of callables, found function"):
        evorobo.run_experiment(RAW, tmp_path / "x.db", quiet=True, callbacks=sphere)
    with pytest.raises(UserError, match=r"^callbacks: 3 is not callable"):
        evorobo.run_experiment(RAW, tmp_path / "x.db", quiet=True, callbacks=[3])
    assert not (tmp_path / "x.db").exists()
    with pytest.raises(UserError, match=r"callback '<lambda>' returned True: return None to go "
                                        r"on or evorobo.Stop"):
        evorobo.run_experiment(RAW, tmp_path / "y.db", quiet=True,
                               callbacks=[lambda r, s: True])


def test_run_segment_takes_callbacks():
    config = resolve_config(RAW)
    rec = Recorder(stop_at=(1, 2))
    out = run_segment(config, 1, None, 5, callbacks=[rec])
    assert [r["generation"] for r, _ in rec.calls] == [0, 1, 2] and rec.ended == [(1, 2)]
    assert out["finished"] and out["checkpoint"]["meta"]["stops"] == {"reason": "callback"}
    assert out["final"]["generations_run"] == 3
    same_run = run_segment(config, 1, None, 3, stop_at=2)  # how the runner replays a stop
    assert same_run["checkpoint"]["meta"] == out["checkpoint"]["meta"]


EXT = {"experiment": {"name": "ext", "runs": 2, "seed": 4},
       "task": {"kind": "external", "maximize": False, "deterministic": True},
       "genome": {"kind": "vector", "length": 3, "low": -1.0, "high": 1.0},
       "evolution": {"population": 10, "generations": 6, "mutation": 0.5, "crossover": 0.3}}


def drive(db, callbacks=None):
    with evorobo.AskTell(EXT, db, segment=3, callbacks=callbacks) as experiment:
        for run in experiment.runs():
            while not run.finished:
                batch = run.ask()
                run.tell([float(np.sum(g ** 2)) for g in batch.genomes])


def test_ask_tell_callbacks_stop_and_raise(tmp_path):
    rec = Recorder(stop_at=(0, 2))
    drive(tmp_path / "a.db", [rec])
    assert [(run.run, r["generation"]) for r, run in rec.calls] == \
        [(0, 0), (0, 1), (0, 2), *((1, g) for g in range(6))]
    assert rec.ended == [(0, 2), (1, 5)] and rec.closed == 1
    with Store(tmp_path / "a.db", readonly=True) as s:
        gens = s.generations()
        for r, run in rec.calls:
            row = gens[(gens["run"] == run.run) & (gens["generation"] == r["generation"])]
            assert row["best"].item() == r["best"] and row["mean"].item() == r["mean"]
        assert list(s.runs()["generations_run"]) == [3, 6]
    from evorobo.runs.export import status_rows

    assert status_rows(tmp_path / "a.db")[0][0]["stopped"] == {"callback": 1}
    # a callback that raises: one line, the generation told is stored, the run resumes
    bad = Recorder(raise_at=(0, 4))
    with pytest.raises(UserError) as err:
        drive(tmp_path / "b.db", [bad])
    assert "\n" not in str(err.value) and str(err.value).startswith(
        "experiment 'ext', run 0, generation 4: callback 'Recorder' raised ValueError: bad "
        "thing; the generation told is stored")
    with Store(tmp_path / "b.db", readonly=True) as s:
        assert s.generations()["generation"].max() == 4
    drive(tmp_path / "b.db")
    drive(tmp_path / "u.db")
    same(tmp_path / "b.db", tmp_path / "u.db")

"""The worked example of docs/strategies.md ("Adding a strategy"): examples/one_plus_one_es.py,
a (1+1)-ES with the 1/5th rule in one file, registered by one line, runs through the normal
runner and store: its records match a plain NumPy (1+1)-ES drawing the same numbers, an
interrupted run resumes bit for bit, a checkpoint of another version is refused with one line,
`evorobo status` and the report read its numbers from its class."""

from __future__ import annotations

import importlib
import json
import math

import numpy as np
import pytest

from evorobo.errors import UserError
from evorobo.evolve.run_contract import run_rng
from evorobo.evolve.strategies import registry
from evorobo.genomes.rand import draw_seed
from evorobo.runs import batch
from evorobo.runs.store import Store
from evorobo.tasks.resolve import resolve_config
from tests.evolve.strategies.tasks import sphere_f
from tests.runs.helpers import assert_same_results, run_interrupted

RAW = {"experiment": {"name": "es", "seed": 11, "runs": 2},
       "task": {"kind": "tests.evolve.strategies.tasks:sphere"},
       "evolution": {"strategy": "one-plus-one", "generations": 150, "stop_at_success": False},
       "strategy": {"sigma": 0.2}}


@pytest.fixture
def es(monkeypatch):
    """The example's class, registered for the test only (its module's last line registers it
    on first import; the registry is put back after)."""
    monkeypatch.setattr(registry, "STRATEGIES", dict(registry.STRATEGIES))
    monkeypatch.setattr(registry, "_DRIVERS", {})
    mod = importlib.import_module("examples.one_plus_one_es")
    registry.register(mod.OnePlusOneES)
    return mod.OnePlusOneES


def config(**evolution):
    raw = json.loads(json.dumps(RAW))
    raw["evolution"].update(evolution)
    return resolve_config(raw)


def run(db, segment=1000, interrupt=False, monkeypatch=None):
    if not interrupt:
        return batch.run_experiment(config(), db, quiet=True, segment_generations=segment)
    run_interrupted(config(), db, monkeypatch, segment)


def reference_run(run_index: int, generations: int, sigma: float):
    """(best fitness of each generation's genome, sigma after it): the (1+1)-ES in plain NumPy,
    drawing from the run's Generator in the example's order."""
    low, high, n = np.full(10, -5.0), np.full(10, 5.0), 10
    rng = run_rng(RAW["experiment"]["seed"], run_index)
    parent = low + rng.random(n) * (high - low)
    draw_seed(rng)  # the evaluation seed (a deterministic task does not use it)
    f_parent = sphere_f(parent)
    best, sigmas = [f_parent], [sigma]
    for _ in range(generations - 1):
        child = np.clip(parent + sigma * (high - low) * rng.standard_normal(n), low, high)
        draw_seed(rng)
        f_child = sphere_f(child)
        won = f_child <= f_parent
        sigma *= math.exp((0.8 if won else -0.2) / math.sqrt(n + 1))
        if won:
            parent, f_parent = child, f_child
        best.append(f_child)
        sigmas.append(sigma)
    return best, sigmas


def test_the_example_runs_through_the_runner_as_a_plain_es_would(es, tmp_path):
    db = tmp_path / "es.db"
    run(db)
    with Store(db, readonly=True) as s:
        gens, metrics, runs = s.generations(), s.metrics(), s.runs()
    assert (runs["status"] == "done").all() and len(runs) == 2
    for r in (0, 1):
        best, sigmas = reference_run(r, 150, 0.2)
        g = gens[gens["run"] == r].sort_values("generation")
        assert g["best"].tolist() == best  # each generation's one genome, bit for bit
        m = metrics[(metrics["run"] == r) & (metrics["name"] == "sigma")]
        assert m.sort_values("generation")["value"].tolist() == sigmas
        final = float(runs[runs["index"] == r]["best_fitness"].iloc[0])
        assert final == min(best) < best[0] / 10  # it made progress on the sphere


def test_an_interrupted_run_resumes_bit_for_bit(es, tmp_path, monkeypatch):
    ref, db = tmp_path / "ref.db", tmp_path / "int.db"
    run(ref)
    run(db, segment=37, interrupt=True, monkeypatch=monkeypatch)
    with Store(db, readonly=True) as s:
        assert s.con.execute("SELECT COUNT(*) FROM checkpoints").fetchone()[0] == 1
    run(db, segment=37)
    assert_same_results(ref, db)
    with Store(ref, readonly=True) as a, Store(db, readonly=True) as b:
        assert a.metrics().reset_index(drop=True).equals(b.metrics().reset_index(drop=True))


def test_a_checkpoint_of_another_version_is_refused_with_one_line(es, tmp_path, monkeypatch):
    db = tmp_path / "v.db"
    run(db, segment=5, interrupt=True, monkeypatch=monkeypatch)
    monkeypatch.setattr(es, "VERSION", es.VERSION + 1)
    with pytest.raises(UserError) as err:
        run(db, segment=5)
    text = str(err.value)
    assert "\n" not in text and "strategy 'one-plus-one' reads version 2" in text
    assert "table checkpoints" in text


def test_status_and_report_read_its_class(es, tmp_path):
    from evorobo.report import strategy_info
    from evorobo.runs.export import status_rows

    db = tmp_path / "s.db"
    run(db)
    (row,), _ = status_rows(db)
    assert row["strategy"] == "one-plus-one"
    assert set(row["strategy_status"]) == {"sigma", "success_rate"}
    assert 0 < row["strategy_status"]["success_rate"] < 1
    cfg = config()
    assert strategy_info.label(cfg) == "(1+1)-ES"
    assert "evolution.population" not in strategy_info.settings(cfg)
    assert "evolution.mutation" not in strategy_info.settings(cfg)


def test_keys_it_does_not_read_are_refused(es):
    with pytest.raises(UserError, match="evolution.population: not read by"):
        config(population=20)
    with pytest.raises(UserError, match="strategy.sigma"):
        resolve_config({**json.loads(json.dumps(RAW)), "strategy": {"sigma": -1}})


def test_unregistered_it_is_an_unknown_strategy():
    assert "one-plus-one" not in registry.names()
    with pytest.raises(UserError, match="evolution.strategy"):
        resolve_config(json.loads(json.dumps(RAW)))


def test_an_entry_point_names_it_without_register(monkeypatch):
    """What worker processes and the command line use: the `evorobo.strategies` group."""
    from importlib.metadata import EntryPoint

    monkeypatch.setattr(registry, "STRATEGIES", dict(registry.STRATEGIES))
    monkeypatch.setattr(registry, "_DRIVERS", {})
    registry.STRATEGIES.pop("one-plus-one", None)
    ep = EntryPoint("one-plus-one", "examples.one_plus_one_es:OnePlusOneES",
                    registry.ENTRY_POINT_GROUP)
    monkeypatch.setattr(registry, "entry_point_strategies", lambda: {ep.name: ep})
    assert registry.names()[-1] == "one-plus-one"
    assert registry.get("one-plus-one").label == "(1+1)-ES"
    assert config()["strategy"] == {"sigma": 0.2, "damping": None}

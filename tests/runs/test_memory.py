"""A population too big for the machine is refused before anything is allocated,
naming both sizes; the estimate reads the genome space as it holds genomes in memory."""

from __future__ import annotations

import tracemalloc
from pathlib import Path

import pytest

from evorobo.cli import main
from evorobo.runs import memory_check
from evorobo.tasks.resolve import build_problem, load_config
from tests.test_probes import CONFIG, SMALL, one_line_error

ROOT = Path(__file__).resolve().parents[2]
FSM = ROOT / "examples" / "santafe-fsm.toml"


@pytest.mark.parametrize("config,sets", [
    (CONFIG, ["evolution.population=10000000"]),  # the largest population allowed
    (FSM, ["genome.states=100000", "genome.max_states=100000", "evolution.population=20000",
           "experiment.runs=1"]),
])
def test_huge_populations_are_refused_before_allocating(tmp_path, capsys, config, sets):
    db = tmp_path / "m.db"
    tracemalloc.start()  # NumPy's arrays are traced too
    try:
        rc = main(["run", str(config), "--db", str(db), "--quiet",
                   *sum((["--set", s] for s in sets), [])])
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    line = one_line_error(capsys, rc, "evolution.population", "need about", "available")
    # refused before the population is allocated (it needs GiB): a small peak, not a short time
    assert "GiB" in line and peak < 256 * 2**20 and not db.exists()


def test_the_estimate_counts_genomes_as_held(monkeypatch):
    gp = build_problem(load_config(CONFIG))
    assert memory_check.genome_bytes(gp.space) == gp.space.cfg.max_size * 2 + 5  # padded code rows
    fsm = build_problem(load_config(FSM, ["genome.max_states=1000"]))
    assert memory_check.genome_bytes(fsm.space) >= 1000 * 2 * (1 + 4)  # int8 actions, int32 next
    monkeypatch.setattr(memory_check, "available", lambda: 64 * 2**20)
    need = memory_check.check(gp, 1000)  # 1000 genomes fit in 64 MiB
    with pytest.raises(memory_check.UserError, match="x 4 runs at once"):
        memory_check.check(gp, need // 1000 * 10, at_once=4)


def test_a_run_that_fits_is_not_refused(tmp_path):
    assert main(["run", str(CONFIG), "--db", str(tmp_path / "ok.db"), "--quiet", *SMALL]) == 0


ME_TOML = """
[experiment]
name = "big"
seed = 3
[task]
kind = "tests.evolve.strategies.tasks:described"
[evolution]
strategy = "map-elites"
population = 12
generations = 2
[strategy]
descriptors = ["d0", "d1"]
bins = [100000, 100000]
low = [0, 0]
high = [1, 1]
emitter = "{emitter}"
"""


def _map_elites(tmp_path, bins, emitter="gaussian", generations=2):
    from tests.evolve.strategies.test_map_elites import config

    pytest.importorskip("ribs")
    return config(generations=generations, emitter=emitter, bins=bins)


@pytest.mark.parametrize("emitter", ["gaussian", "genome"])
def test_a_map_elites_archive_too_big_is_refused_before_the_store(tmp_path, capsys, emitter):
    cfg = _map_elites(tmp_path, [100_000, 100_000], emitter)  # 1e10 cells: about a TiB
    path = tmp_path / "me.toml"
    path.write_text(ME_TOML.format(emitter=emitter))
    db = tmp_path / "me.db"
    tracemalloc.start()
    try:
        rc = main(["run", str(path), "--db", str(db), "--quiet"])
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    one_line_error(capsys, rc, "strategy.bins", "10,000,000,000 cells", "available")
    assert peak < 256 * 2**20 and not db.exists()
    from evorobo import AskTell

    with pytest.raises(memory_check.UserError, match="strategy.bins: an archive of 10,000,000,000"):
        AskTell(cfg, db)
    assert not db.exists()


@pytest.mark.parametrize("emitter", ["gaussian", "genome"])
def test_the_archive_estimate_is_what_pyribs_allocates(tmp_path, emitter):
    from evorobo.evolve.run_contract import evolution_params
    from evorobo.evolve.strategies.registry import driver

    cfg = _map_elites(tmp_path, [300, 200], emitter, generations=1)
    problem = build_problem(cfg)
    params = evolution_params(cfg)
    drv = driver(cfg)
    need, what, key = drv.memory_bytes(problem, params, 0)  # no genomes kept: the grid alone
    assert (what, key) == ("an archive of 60,000 cells (300 x 200)", "strategy.bins")
    tracemalloc.start()
    try:
        archive = drv._archive(problem, params, 1 if emitter == "genome" else problem.space.dim,
                               1)
        held = tracemalloc.get_traced_memory()[0]
    finally:
        tracemalloc.stop()
    assert archive.cells == 60_000
    assert 0.95 * held <= need / 2 <= 1.05 * held  # one copy of the grid as pyribs allocates it
    # the genome emitter keeps a genome for each cell filled (at most one per genome scored)
    kept = drv.memory_bytes(problem, params, 100)[0] - need
    assert kept == (2 * 100 * params.population if emitter == "genome" else 0)


def test_an_archive_that_fits_is_counted_and_run(tmp_path, monkeypatch):
    from evorobo.runs.batch import run_experiment

    cfg = _map_elites(tmp_path, [6, 6])
    problem = build_problem(cfg)
    small = memory_check.check_config(cfg, problem)
    big = memory_check.check_config(_map_elites(tmp_path, [600, 600]), problem)
    assert big - small == 2 * (600 * 600 - 36) * (8 * (4 + 2 + 3) + 5)
    assert run_experiment(cfg, tmp_path / "ok.db", quiet=True) == 1

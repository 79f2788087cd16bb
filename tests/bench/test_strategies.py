"""`evorobo bench strategies`: every case runs and reports both sides (a benchmark, not a timed
test: no ratio is asserted here)."""

import json

import pytest

pytest.importorskip("cma")
pytest.importorskip("ribs")

from evorobo.cli import main  # noqa: E402


def test_bench_strategies_runs(capsys):
    assert main(["bench", "strategies", "--generations", "2", "--blocks", "1", "--quiet",
                 "--quick"]) == 0
    out = json.loads(capsys.readouterr().out)
    got = {c["strategy"] for c in out["cases"]}
    assert {"cmaes", "map-elites"} <= got
    for c in out["cases"]:
        assert c["ours_ms_per_generation"] > 0 and c["peer_ms_per_generation"] > 0
        assert c["ratio"] == pytest.approx(c["ours_ms_per_generation"]
                                           / c["peer_ms_per_generation"], rel=1e-2)


def test_bad_arguments(capsys):
    assert main(["bench", "strategies", "--blocks", "0"]) == 2
    assert "--blocks" in capsys.readouterr().err


def test_a_converged_cmaes_run_starts_again_on_both_sides():
    """A long bench outlasts one CMA-ES run on the sphere: both sides start a new run (outside
    the timing) instead of stopping with "the run is finished"."""
    from evorobo.bench import strategies as bench

    ours, peer = bench._Ours(bench._config("cmaes", 2, 6, {}), False), bench._PyCMA(2, 6)
    first_es, after = peer.es, 0
    for _ in range(1500):  # until both sides started again, then a few steps more
        assert ours.step() >= 0 and peer.step() >= 0
        after += ours.starts > 1 and peer.es is not first_es
        if after > 20:
            break
    assert ours.starts > 1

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
